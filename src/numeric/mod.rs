//! Scalar numerics the numerics policy needs: rounding-error bounds, accurate
//! products, a stable quadratic, and polynomial roots of degree ≤ 4 (the
//! guaranteed bracketed solver, and Ferrari's closed form as the fragile
//! comparison). Each function states its error bound.

mod error_bound;
mod ferrari;
mod polynomial_roots;
mod products;
mod quadratic;
mod real;

pub use error_bound::{UNIT_ROUNDOFF, gamma, next_float_down, next_float_up};
pub use ferrari::{cardano_cubic_roots, ferrari_quartic_roots};
pub use polynomial_roots::{
    Roots, eval_error_bound, eval_polynomial, polynomial_roots, polynomial_roots_in, polynomial_roots_in_with,
};
pub use products::{difference_of_products, sum_of_products, two_product};
pub use quadratic::{solve_quadratic, solve_quadratic_half_b, solve_quadratic_half_b_f64};
pub use real::Real;
