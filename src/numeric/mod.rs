//! Scalar numerics the numerics policy needs: rounding-error bounds, accurate
//! products, and a stable quadratic. Each function states its error bound.

mod error_bound;
mod products;
mod quadratic;

pub use error_bound::{UNIT_ROUNDOFF, gamma, next_float_down, next_float_up};
pub use products::{difference_of_products, sum_of_products, two_product};
pub use quadratic::{solve_quadratic, solve_quadratic_half_b};
