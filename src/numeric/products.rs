//! Accurate products: error-free transformation of a product, and Kahan's
//! difference of products (Jeannerod, Louvet & Muller 2013: error ≤ 1.5 ulp).

use crate::float::mul_add;

/// `(p, e)` with `p = fl(a·b)` and `p + e = a·b` exactly (barring underflow):
/// the FMA-based TwoProduct of Ogita, Rump & Oishi (2005).
#[inline]
pub fn two_product(a: f32, b: f32) -> (f32, f32) {
    let p = a * b;
    (p, mul_add(a, b, -p))
}

/// `a·b − c·d` by Kahan's algorithm: within 1.5 ulp of the exact value (Jeannerod
/// et al., Math. Comp. 2013), so its sign is always right — unlike the naive form,
/// which loses every digit when the two products nearly cancel (discriminants,
/// cross products, edge functions).
///
/// ```
/// use lancer::numeric::difference_of_products;
/// let (a, b) = (1.0f32 + f32::EPSILON, 1.0f32 - f32::EPSILON);
/// // a·b − 1 = −ε²: the naive form rounds a·b to 1 and returns 0.
/// assert_eq!(a * b - 1.0, 0.0);
/// assert_eq!(difference_of_products(a, b, 1.0, 1.0), -f32::EPSILON * f32::EPSILON);
/// ```
#[inline]
pub fn difference_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let err = mul_add(-c, d, cd); // exact: cd − c·d
    let dop = mul_add(a, b, -cd);
    dop + err
}

/// `a·b + c·d`, with the same 1.5-ulp bound as [`difference_of_products`].
#[inline]
pub fn sum_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let err = mul_add(c, d, -cd); // exact: c·d − cd
    let sop = mul_add(a, b, cd);
    sop + err
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ulps_from(x: f32, exact: f64) -> f64 {
        let ulp = (x.abs().max(f32::MIN_POSITIVE) as f64) * f32::EPSILON as f64;
        (x as f64 - exact).abs() / ulp
    }

    proptest! {
        // Jeannerod et al.: |dop − exact| ≤ 1.5 ulp(exact) without under/overflow.
        #[test]
        fn difference_of_products_within_1_5_ulp(
            a in -1e6f32..1e6, b in -1e6f32..1e6, c in -1e6f32..1e6, d in -1e6f32..1e6,
        ) {
            let exact = a as f64 * b as f64 - c as f64 * d as f64;
            let got = difference_of_products(a, b, c, d);
            if exact.abs() > 1e-30 {
                prop_assert!(ulps_from(got, exact) <= 1.5, "{got} vs {exact}");
            }
        }

        #[test]
        fn nearly_cancelling_products_keep_their_sign(a in 1.0f32..2.0, k in 1i32..8) {
            // c·d = a·a exactly-ish, perturbed by k ulps: the sign must survive.
            let c = a + k as f32 * f32::EPSILON;
            let exact = a as f64 * a as f64 - c as f64 * a as f64;
            let got = difference_of_products(a, a, c, a);
            prop_assert_eq!(got < 0.0, exact < 0.0);
        }

        #[test]
        fn two_product_is_error_free(a in -1e10f32..1e10, b in -1e10f32..1e10) {
            let (p, e) = two_product(a, b);
            prop_assert_eq!(p as f64 + e as f64, a as f64 * b as f64);
        }
    }
}
