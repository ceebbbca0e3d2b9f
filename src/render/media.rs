//! The media a ray is inside: a fixed-capacity stack of (object, index of
//! refraction), copied with each refracted ray (no allocation), for nested
//! dielectrics such as water in a glass.

/// Most media a ray can be inside at once; entering one more is counted
/// (`RayStats::media_overflow`) and treated as not entering.
pub const MAX_NESTED_MEDIA: usize = 8;

/// The dielectrics enclosing a ray, innermost last, above an ambient medium.
///
/// Closed, outward-oriented surfaces are assumed: a refracted ray crossing a surface
/// against its normal enters the object, along it leaves. Leaving removes that
/// object's entry wherever it is (overlapping volumes leave in any order); the
/// current index is the innermost entry's, or the ambient one.
///
/// ```
/// use lancer::render::MediumStack;
/// let air = MediumStack::new(1.0);
/// let (n1, n2, in_glass) = air.crossing(0, 1.5, true);
/// assert_eq!((n1, n2), (1.0, 1.5));
/// let (n1, n2, in_water) = in_glass.unwrap().crossing(1, 1.33, true);
/// assert_eq!((n1, n2), (1.5, 1.33));
/// let (n1, n2, back) = in_water.unwrap().crossing(1, 1.33, false);
/// assert_eq!((n1, n2), (1.33, 1.5));
/// assert_eq!(back.unwrap(), in_glass.unwrap());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MediumStack {
    objects: [u32; MAX_NESTED_MEDIA],
    iors: [f32; MAX_NESTED_MEDIA],
    len: u8,
    ambient: f32,
}

/// Equal when the same media enclose the ray in the same order above the same
/// ambient medium (the slots beyond the top are not compared: they keep whatever
/// was popped).
impl PartialEq for MediumStack {
    fn eq(&self, o: &MediumStack) -> bool {
        let n = self.len as usize;
        self.len == o.len
            && self.ambient == o.ambient
            && self.objects[..n] == o.objects[..n]
            && self.iors[..n] == o.iors[..n]
    }
}

impl MediumStack {
    /// No enclosing object: the ambient medium of index `ambient_ior` (1 for air).
    pub const fn new(ambient_ior: f32) -> MediumStack {
        MediumStack { objects: [0; MAX_NESTED_MEDIA], iors: [0.0; MAX_NESTED_MEDIA], len: 0, ambient: ambient_ior }
    }

    /// The index of refraction of the innermost medium.
    #[inline]
    pub fn current(&self) -> f32 {
        if self.len == 0 { self.ambient } else { self.iors[self.len as usize - 1] }
    }

    /// How many objects enclose the ray.
    #[inline]
    pub fn depth(&self) -> usize {
        self.len as usize
    }

    /// Whether `object` encloses the ray.
    #[inline]
    pub fn contains(&self, object: u32) -> bool {
        self.objects[..self.len as usize].contains(&object)
    }

    /// Crossing the surface of `object` (interior index `ior`), entering or
    /// leaving: the indices `(n1, n2)` on the incident and far sides, and the stack
    /// beyond the surface — `None` if entering would exceed [`MAX_NESTED_MEDIA`]
    /// (the caller counts it and keeps the stack).
    ///
    /// Leaving an object that is not on the stack (a ray that started inside it)
    /// goes from `ior` to the current medium.
    #[inline]
    pub fn crossing(&self, object: u32, ior: f32, entering: bool) -> (f32, f32, Option<MediumStack>) {
        let n1 = self.current();
        if entering {
            if self.contains(object) {
                // Already inside (an inner face of the same object): no change.
                return (n1, n1, Some(*self));
            }
            let mut next = *self;
            if (next.len as usize) < MAX_NESTED_MEDIA {
                next.objects[next.len as usize] = object;
                next.iors[next.len as usize] = ior;
                next.len += 1;
                (n1, ior, Some(next))
            } else {
                (n1, ior, None)
            }
        } else {
            match self.objects[..self.len as usize].iter().position(|&o| o == object) {
                Some(k) => {
                    let mut next = *self;
                    let len = next.len as usize;
                    next.objects.copy_within(k + 1..len, k);
                    next.iors.copy_within(k + 1..len, k);
                    next.len -= 1;
                    (n1, next.current(), Some(next))
                }
                None => (ior, n1, Some(*self)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_is_reported_and_leaves_the_stack() {
        let mut s = MediumStack::new(1.0);
        for k in 0..MAX_NESTED_MEDIA as u32 {
            s = s.crossing(k, 1.1 + k as f32 * 0.01, true).2.unwrap();
        }
        assert_eq!(s.depth(), MAX_NESTED_MEDIA);
        assert!(s.crossing(99, 2.0, true).2.is_none());
    }

    #[test]
    fn overlapping_volumes_leave_in_any_order() {
        let s = MediumStack::new(1.0);
        let s = s.crossing(0, 1.5, true).2.unwrap();
        let s = s.crossing(1, 1.3, true).2.unwrap();
        // Leaving the outer one first: the inner stays current.
        let (n1, n2, s) = s.crossing(0, 1.5, false);
        assert_eq!((n1, n2), (1.3, 1.3));
        let s = s.unwrap();
        assert_eq!(s.depth(), 1);
        let (n1, n2, s) = s.crossing(1, 1.3, false);
        assert_eq!((n1, n2, s.unwrap().depth()), (1.3, 1.0, 0));
    }

    #[test]
    fn leaving_an_unknown_object_starts_inside_it() {
        let (n1, n2, s) = MediumStack::new(1.0).crossing(4, 1.5, false);
        assert_eq!((n1, n2), (1.5, 1.0));
        assert_eq!(s.unwrap().depth(), 0);
        let water = MediumStack::new(1.33);
        assert_eq!(water.current(), 1.33);
    }
}
