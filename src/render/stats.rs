//! Ray counts of a render: the rays traced by kind, and the rays a naive Whitted
//! tracer would have traced that this one did not ("skip what a scene doesn't
//! need"). Kept per thread and summed, so counting costs an add and no atomics.

use core::ops::AddAssign;

/// What a render traced and what it saved.
///
/// The naive tracer of the comparison casts, at every hit, one shadow ray per
/// point light and n² (or N) per area light, a reflection ray and a refraction ray,
/// down to the maximum depth. The `skipped_*` and `cut_*` fields count the rays of
/// that tracer this one did not cast, each for one reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayStats {
    /// Camera (primary) rays.
    pub camera: u64,
    /// Mirror-reflection rays.
    pub reflection: u64,
    /// Refraction (transmission) rays.
    pub refraction: u64,
    /// Shadow rays toward point, spot and directional lights (any-hit queries).
    pub shadow_point: u64,
    /// Shadow rays toward samples of area lights (any-hit queries).
    pub shadow_area: u64,
    /// Shadow rays that found an occluder.
    pub shadow_occluded: u64,
    /// Shadow rays not cast: the light (or that light sample) is behind the
    /// surface, faces away from it, or lies outside a spot's cone.
    pub skipped_shadow_behind: u64,
    /// Shadow rays not cast: the surface has no diffuse or specular term.
    pub skipped_shadow_no_local: u64,
    /// Refraction rays not cast at opaque surfaces.
    pub skipped_refraction_opaque: u64,
    /// Reflection rays not cast at surfaces without a mirror term.
    pub skipped_reflection_none: u64,
    /// Secondary rays not cast because their weight fell under the threshold.
    pub cut_weight: u64,
    /// Secondary rays not cast because the maximum depth was reached.
    pub cut_depth: u64,
    /// Refraction rays replaced by reflection (total internal reflection).
    pub total_internal_reflection: u64,
    /// Refractions that would have entered a medium beyond the stack's capacity.
    pub media_overflow: u64,
    /// Rays (camera, reflection, refraction) tested against the visible area lights.
    pub emitter_tests: u64,
}

impl RayStats {
    /// Every ray traced through the scene (closest-hit and any-hit queries).
    pub fn traced(&self) -> u64 {
        self.camera + self.reflection + self.refraction + self.shadow_point + self.shadow_area
    }

    /// Every shadow ray traced.
    pub fn shadow(&self) -> u64 {
        self.shadow_point + self.shadow_area
    }

    /// Every ray the naive tracer would have cast that this one did not. (Rays cut
    /// off count once each, not with the subtrees they would have spawned.)
    pub fn saved(&self) -> u64 {
        self.skipped_shadow_behind
            + self.skipped_shadow_no_local
            + self.skipped_refraction_opaque
            + self.skipped_reflection_none
            + self.cut_weight
            + self.cut_depth
    }
}

impl AddAssign for RayStats {
    fn add_assign(&mut self, o: RayStats) {
        self.camera += o.camera;
        self.reflection += o.reflection;
        self.refraction += o.refraction;
        self.shadow_point += o.shadow_point;
        self.shadow_area += o.shadow_area;
        self.shadow_occluded += o.shadow_occluded;
        self.skipped_shadow_behind += o.skipped_shadow_behind;
        self.skipped_shadow_no_local += o.skipped_shadow_no_local;
        self.skipped_refraction_opaque += o.skipped_refraction_opaque;
        self.skipped_reflection_none += o.skipped_reflection_none;
        self.cut_weight += o.cut_weight;
        self.cut_depth += o.cut_depth;
        self.total_internal_reflection += o.total_internal_reflection;
        self.media_overflow += o.media_overflow;
        self.emitter_tests += o.emitter_tests;
    }
}
