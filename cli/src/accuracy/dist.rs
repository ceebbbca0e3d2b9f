//! The stress distributions, by name. Each routine uses the ones that apply to
//! it (`Routine::dists`); every distribution draws scene and ray in f64 and
//! rounds them to the f32 inputs once, and the references take those f32 inputs.

use std::fmt;

/// A stress distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Origin at distance/size ρ ≈ 10^k (×10^U(0, 0.1); for k = 0, from 1.1),
    /// unit scale, aim area-uniform over 1.25× the shape's silhouette/extent.
    Distance(i32),
    /// Hits at a grazing angle: sin of the angle to the tangent plane (sphere) or
    /// cos of the angle to the normal (triangle) log-uniform in 10⁻³..10⁻¹,
    /// ρ log-uniform 1.1..10³.
    Grazing,
    /// Rays near a silhouette: the line's distance from tangency δ relative,
    /// δ log-uniform in 2u..10⁻³ (u = 2⁻²⁴), either side; ρ log-uniform 1.1..10³.
    Silhouette,
    /// Origins just outside the surface, ρ = 1 + 10^U(−6, −1) (secondary rays
    /// leaving it, or grazing it), aim as for the distances: the near root is
    /// tiny, where the textbook root formula cancels.
    NearSurface,
    /// Log-uniform scales: size 10^U(−4, 4), placed 10^U(−1, 3) sizes from the
    /// world origin, |d| 10^U(−3, 3), ρ log-uniform 1.1..10³.
    Scales,
    /// Quadratics with widely spread roots: each root ±10^U(−4, 4), a 10^U(−2, 2).
    Spread,
    /// Quadratics near a double root: t₁ = t₀·(1 ± 10^U(−7, −1)).
    NearDouble,
    /// Rays aimed at the shared edge of two triangles (offset 0 or ±10^U(−9, −3)
    /// of the size across it); scored on the pair: a false miss is a leak.
    Edges,
    /// Rays aimed at the shared vertex of a closed fan of 5–8 triangles (offset 0
    /// or 10^U(−9, −3) of the size); a false miss is a leak.
    Vertices,
    /// A camera at k times the torus's major radius R from its centre (the
    /// issue's 3R and 100R), aimed at a point uniform in the torus's box.
    Camera(u32),
}

/// The distance distributions, 10⁰ … 10⁵.
pub const DISTANCES: [Dist; 6] =
    [Dist::Distance(0), Dist::Distance(1), Dist::Distance(2), Dist::Distance(3), Dist::Distance(4), Dist::Distance(5)];

impl Dist {
    /// Every distribution, in table order.
    pub fn all() -> Vec<Dist> {
        let mut v = DISTANCES.to_vec();
        v.extend([
            Dist::Grazing,
            Dist::Silhouette,
            Dist::NearSurface,
            Dist::Scales,
            Dist::Spread,
            Dist::NearDouble,
            Dist::Edges,
            Dist::Vertices,
            Dist::Camera(3),
            Dist::Camera(100),
        ]);
        v
    }

    /// The command-line and table name.
    pub fn name(self) -> String {
        match self {
            Dist::Distance(k) => {
                if k == 0 {
                    "dist-1".into()
                } else {
                    format!("dist-1e{k}")
                }
            }
            Dist::Grazing => "grazing".into(),
            Dist::Silhouette => "silhouette".into(),
            Dist::NearSurface => "near-surface".into(),
            Dist::Scales => "scales".into(),
            Dist::Spread => "spread".into(),
            Dist::NearDouble => "near-double".into(),
            Dist::Edges => "edges".into(),
            Dist::Vertices => "vertices".into(),
            Dist::Camera(k) => format!("camera-{k}R"),
        }
    }

    /// Parses [`Dist::name`].
    pub fn from_name(name: &str) -> Option<Dist> {
        Dist::all().into_iter().find(|d| d.name() == name)
    }
}

impl fmt::Display for Dist {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for d in Dist::all() {
            assert_eq!(Dist::from_name(&d.name()), Some(d));
        }
        assert_eq!(Dist::Distance(4).name(), "dist-1e4");
        assert_eq!(Dist::from_name("dist-1e6"), None);
        assert_eq!(Dist::from_name("camera-100R"), Some(Dist::Camera(100)));
    }
}
