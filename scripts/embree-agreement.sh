#!/usr/bin/env bash
# Agreement of `lancer trace --accel X` with Embree (etrace, robust mode) on the same
# ray files, for every shared mesh, ray kind and accelerator.
#
#   scripts/embree-agreement.sh [ACCELS] [N]
#
# ACCELS: comma-separated (default: every structure but brute); N rays per set
# (default 1000000). Needs ../shared/fixtures, ../shared/tools/etrace.c and
# libembree-dev (etrace is built into /tmp/etrace if missing). Prints one line per
# (mesh, kind, accel): rays, hit/miss disagreements, t disagreements (relative 1e-4),
# same-t primitive ties; for shadow rays the differing occlusion bytes.
set -euo pipefail
cd "$(dirname "$0")/.."
ACCELS=${1:-bvh,bvh2,grid,octree,kdtree,bsp}
N=${2:-1000000}
SHARED=../shared
E=/tmp/etrace/etrace
R=${RAYS_DIR:-/tmp/rays}
if [ ! -x "$E" ]; then mkdir -p /tmp/etrace && cp "$SHARED"/tools/etrace.c "$SHARED"/tools/Makefile /tmp/etrace/ && make -s -C /tmp/etrace; fi
cargo build -q --release -p lancer-cli
L=target/release/lancer
mkdir -p "$R"
printf '%-18s %-8s %-7s %9s %9s %9s %9s\n' mesh kind accel rays hit/miss t-diff ties
for m in stanford_bunny utah_teapot teapot_in_stadium thin_triangles spot suzanne; do
  M=$SHARED/fixtures/$m.obj
  for k in primary diffuse shadow; do
    rays=$R/$m.$k.$N.rays
    [ -f "$rays" ] || "$E" gen "$M" $k "$N" 1 "$rays" 2>/dev/null
    if [ $k = shadow ]; then
      "$E" occl "$M" "$rays" "$R/ref.occ" 1 robust >/dev/null
    else
      "$E" trace "$M" "$rays" "$R/ref.hits" 1 robust >/dev/null
    fi
    for a in ${ACCELS//,/ }; do
      if [ $k = shadow ]; then
        "$L" trace "$M" "$rays" --out "$R/l.occ" --query occluded --accel "$a" >/dev/null
        d=$(cmp -l "$R/ref.occ" "$R/l.occ" | wc -l)
        printf '%-18s %-8s %-7s %9s %9s %9s %9s\n' $m $k $a "$N" "$d" - -
      else
        "$L" trace "$M" "$rays" --out "$R/l.hits" --accel "$a" >/dev/null
        c=$("$E" cmp "$R/ref.hits" "$R/l.hits" || true)
        hm=$(sed 's/.*"hit_miss_disagree":\([0-9]*\).*/\1/' <<<"$c")
        td=$(sed 's/.*"t_disagree":\([0-9]*\).*/\1/' <<<"$c")
        ti=$(sed 's/.*"prim_differs_same_t":\([0-9]*\).*/\1/' <<<"$c")
        printf '%-18s %-8s %-7s %9s %9s %9s %9s\n' $m $k $a "$N" "$hm" "$td" "$ti"
      fi
    done
  done
done
