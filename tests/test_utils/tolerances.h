// Named tolerances of the unit tests, each with the reason for its size. A test that needs a
// tolerance derived from its own parameters (a finite-difference step, a sample count) derives
// it next to the check and says how.
#pragma once

namespace quadtune::testing {

/// Exact algebra evaluated in double on O(1)..O(10) numbers (rotations, products of a few
/// sines and cosines): a handful of roundings of ~1.1e-16 each, times the magnitude; 1e-14 leaves
/// a factor ~10 above the worst observed rounding and is far below any modelling error.
inline constexpr double kRoundoffTol = 1e-14;

/// Closed-form trajectories (sin/cos of arguments up to ~100 rad, amplitudes <= 10): the argument
/// itself is rounded to ~1e-14 at 100 rad (|t w| eps), times amplitude and w^3 <= 10.
inline constexpr double kClosedFormTol = 1e-12;

/// Identities of equations.md, evaluated with exact (dual-number) derivatives in double: both
/// sides are sums of ~20 terms of size up to ~1e3 (F/m, Y e2, alpha/Gamma), so cancellation
/// leaves ~1e3 * 1e-16 * 20 = 2e-12 relative to the term scale; 1e-9 of the scale is generous
/// and still detects any wrong coefficient, sign or missing term.
inline constexpr double kIdentityTol = 1e-9;

/// An equilibrium evaluated in double: m g / m - g and friends differ from 0 by an ulp of g
/// (~2e-15); 1e-12 allows for the observer and filter rows (gains up to 100 times that).
inline constexpr double kEquilibriumTol = 1e-12;

/// Relative round-trip error of the 4x4 mixer: w^2 ~ 1e6 and F, tau ~ 1e2 are mapped with
/// coefficients b l, c ~ 1e-5..1e-8; the closed-form inverse loses at most cond(M) ~ 1e4 eps.
inline constexpr double kMixerRelTol = 1e-11;

/// Integrators on a polynomial trajectory they integrate exactly (free fall: degree 2): only
/// rounding remains, ~steps * eps * |p| = 2000 * 2.2e-16 * 40 ~ 2e-11; 1e-10 leaves a factor 5.
inline constexpr double kExactIntegrationTol = 1e-10;

/// Measured = true + noise with the plant at rest (true q = 0): one addition, exact up to
/// eps * |noise| ~ 1e-17; 1e-15 also absorbs a true state of size ~1.
inline constexpr double kHeldNoiseTol = 1e-15;

/// Number of standard deviations of an estimator a statistical check allows: a correct
/// generator fails a 5-sigma two-sided check with probability 6e-7 (and the draws are fixed by the
/// seed, so the test is deterministic anyway).
inline constexpr double kStatSigmas = 5.0;

/// Two accurate integrators of the same smooth closed loop: RK4 at 1 ms errs by ~(w h)^4 / 120
/// ~ 1e-6 relative on its fastest mode (the 100 rad/s filters, w h = 0.1), Dormand-Prince at
/// rtol 1e-8 by less; 1e-4 (the brief's requirement) is far above both and far below any change
/// of the law or the plant.
inline constexpr double kIntegratorAgreementRel = 1e-4;

/// Sampled loop at 1 kHz against the continuous loop: the zero-order hold delays the command by
/// Tc/2 = 0.5 ms and forward Euler advances filters of time constant 10 ms by Tc/Gamma = 0.1 of
/// their range per sample; both are ~5% phase/gain effects at the filter bandwidth, which is what
/// limits the RMSE, so the steady RMSE may differ by at most 5% relative.
inline constexpr double kSampledVsContinuousRel = 0.05;

}  // namespace quadtune::testing
