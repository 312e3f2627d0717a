// The coefficients of two variables of the similarity groups (Sim3 now; Sim2 and RxSO2 later):
// functions of sigma (the log of the scale) and t = theta^2 (the rotation angle squared).
//
// The translation part of exp on Sim3 is W v with (Strasdat, "Local accuracy and global
// consistency for efficient visual SLAM", PhD thesis, 2012, appendix A.5; Eade, "Lie groups for
// 2D and 3D transformations", notes, 2013, the Sim(3) section)
//   W = int_0^1 e^(sigma u) R(u w) du = A I + B hat(w) + C hat(w)^2 = phi_1(hat(w) + sigma I)
// with phi_1(z) = (e^z - 1)/z.  With z = sigma + i theta, e = e^sigma and the rotation
// coefficients a = sin(theta)/theta, b = (1 - cos theta)/theta^2, c = (theta - sin theta)/theta^3,
// d4 = (theta^2/2 + cos theta - 1)/theta^4 of numerics.hpp (none of which cancels), r^2 = |z|^2:
//   A = phi_1(sigma)                  = (e - 1)/sigma
//   B = Im phi_1(z) / theta           = (e (sigma a - cos theta) + 1) / r^2
//   C = (A - Re phi_1(z)) / theta^2   = (A - e (a - sigma b)) / r^2
// and the partial derivatives that dr_exp needs (in sigma, and in t = theta^2):
//   A_s = (e - A)/sigma
//   B_s = (e (sigma a + a - cos theta) - 2 sigma B) / r^2
//   C_s = (A_s - e (a - (sigma + 1) b) - 2 sigma C) / r^2
//   B_t = (e (sigma (c - b) + a)/2 - B) / r^2
//   C_t = (-e ((c - b)/2 - sigma (d4 - c/2)) - C) / r^2
// (from B r^2 = e (sigma a - cos theta) + 1 and C r^2 = A - e (a - sigma b), differentiated with
// a_t = (c - b)/2, b_t = d4 - c/2, (cos theta)_t = -a/2).  These forms were chosen so that the
// only cancellation left is at the origin z = 0 (numerators of order r^2 from terms of order
// one), none along sigma ~ theta or with either variable small alone: their relative error
// falls as eps / r^2 (B, C, B_s, C_s) and a few times that for B_t, C_t.  A and A_s cancel only
// as sigma -> 0 (eps / |sigma|, eps / sigma^2).
//
// Taylor branches.  phi_1(z) = sum z^k / (k+1)!; with z^k = p_k + i theta q_k and
// c_k = (sigma^k - p_k)/t, polynomials in (sigma, t) given by the exact recurrences
//   p_{k+1} = sigma p_k - t q_k,  q_{k+1} = p_k + sigma q_k,  c_{k+1} = sigma c_k + q_k
// (and their t-derivatives), B = sum q_k/(k+1)!, C = sum c_k/(k+1)!, B_s = sum (k+1) q_k/(k+2)!,
// C_s = sum (k+1) c_k/(k+2)!, B_t, C_t from the differentiated recurrences.
// The threshold r^2 < 2, from the truncation and rounding errors measured against long double
// (20000 points per radius; docs/groups/sim3.md has the table and the command):
//   * the 24 terms (degree 23) truncate below k^2 r^k / (k+1)! = 1.5e-19 at r^2 = 2 (k = 24),
//     and their rounding stays below 1.5e-15 there; the disk cannot grow much: at r^2 = 4 the
//     terms of size one cancel to a C_t of 1e-3 for sigma < -1;
//   * the closed forms lose, at r^2 = 2, 1.8e-15 (B, C, B_s), 5.4e-15 (C_s), 5.8e-15 (B_t) and
//     2.3e-14 (C_t, at sigma ~ -1.2, where -e (...) and C cancel by a factor of 4); at r^2 = 1
//     they lose 1.1e-14 (C_s) and 7.6e-14 (C_t).  C_t and B_t enter dr_exp multiplied by
//     theta^2 beside B and C: their error there is below 1.7e-15 of the block.
// A and A_s take the 1D series in sigma below sigma^2 < 1, where their closed forms lose
// eps / sigma^2 (A_s); at sigma^2 = 1 the closed forms are exact to a few eps and the 25 terms
// truncate below 1/26! = 2.5e-27.  The branches are on r^2 and sigma^2, no sqrt: ceres::Jet
// differentiates both sides.
//
// W^-1 (the log): W = phi_1(X), X = hat(w) + sigma I, has the eigenvalues phi_1(sigma) (on the
// axis) and phi_1(sigma +- i theta), so W^-1 = alpha I + beta hat(w) + gamma hat(w)^2 with
//   alpha = 1/A,  beta = -B/D,  gamma = (B^2 - A C + C^2 t) / (A D),
//   D = |phi_1(z)|^2 = (A - C t)^2 + B^2 t          (D > 0 for theta < 2 pi)
// (at sigma = 0: beta = -1/2 and gamma the cot form of SE3's V^-1).  gamma cancels for large
// negative sigma (B^2 ~ A C ~ 1/sigma^4), where gamma t is below eps alpha: harmless.
#pragma once

#include <array>
#include <cmath>

#include "numerics.hpp"

namespace liekit::detail {

// Degree of the Taylor polynomials and the disk r^2 = sigma^2 + theta^2 < limit they cover
// (see above: 24 terms, truncation < 2e-19 at r^2 = 2; the same for float, whose closed forms
// lose the same multiples of its eps there).
inline constexpr int kSimilarityTerms = 24;
template <class S>
inline constexpr double kSimilarityLimit = per_type<S>(2.0, 2.0);
// The 1D branch of A = phi_1(sigma), A_s = phi_1'(sigma) on sigma^2.
template <class S>
inline constexpr double kPhi1Limit = per_type<S>(1.0, 1.0);

// 1/(k+1)! and (k+1)/(k+2)!: the weights of phi_1 and of phi_1'.
inline constexpr auto kPhi1 =
    series<kSimilarityTerms + 1>([](int k) { return 1.0 / factorial(k + 1); });
inline constexpr auto kPhi1Prime =
    series<kSimilarityTerms + 1>([](int k) { return (k + 1.0) / factorial(k + 2); });

// The two-variable thresholds, beside numerics.hpp's kAngleThresholds (for the tests that
// sample both sides of each): the limit is on r^2 = sigma^2 + theta^2, resp. sigma^2.
template <class S>
inline constexpr std::array<Threshold, 2> kSimilarityThresholds = {{
    {"similarity B, C and derivatives (on sigma^2 + theta^2)", kSimilarityLimit<S>},
    {"phi_1(sigma), phi_1'(sigma) (on sigma^2)", kPhi1Limit<S>},
}};

template <class S>
struct SimilarityCoeffs {
  S sigma, t;  // log scale, theta^2
  S scale;     // e^sigma
  S A, B, C;   // W = A I + B hat(w) + C hat(w)^2
  // The partial derivatives of A, B, C in sigma (_s) and t (_t); set by from() when asked.
  S A_s, B_s, C_s, B_t, C_t;

  static SimilarityCoeffs from(const S& sigma, const RotationCoeffs<S>& k, bool derivatives) {
    SimilarityCoeffs m = start(sigma, k, derivatives);
    if (sigma * sigma + k.t < S(kSimilarityLimit<S>)) {
      m.taylor(derivatives);
    } else {
      m.closed(k, derivatives);
    }
    return m;
  }
  // sigma, t, the scale and A (A_s): what both branches of B, C (and derivatives) start from.
  static SimilarityCoeffs start(const S& sigma, const RotationCoeffs<S>& k, bool derivatives) {
    using std::exp;
    SimilarityCoeffs m;
    m.sigma = sigma;
    m.t = k.t;
    m.scale = exp(sigma);
    m.phi1(derivatives);
    return m;
  }

  // alpha, beta, gamma of W^-1 = alpha I + beta hat(w) + gamma hat(w)^2.
  void inverse(S& alpha, S& beta, S& gamma) const {
    const S re = A - C * t;
    const S D = re * re + B * B * t;
    alpha = S(1) / A;
    beta = -B / D;
    gamma = (B * B - A * C + C * C * t) / (A * D);
  }

  // The branches, public for the tests that compare them at the thresholds (from() picks one).
  void phi1(bool derivatives) {
    if (sigma * sigma < S(kPhi1Limit<S>)) {
      A = horner(sigma, kPhi1);
      if (derivatives) A_s = horner(sigma, kPhi1Prime);
    } else {
      A = (scale - S(1)) / sigma;
      if (derivatives) A_s = (scale - A) / sigma;
    }
  }

  // The recurrences for z^k = p_k + i theta q_k and c_k, and their t-derivatives (pt, qt, ct).
  void taylor(bool derivatives) {
    S p(1), q(0), c(0), pt(0), qt(0), ct(0);
    B = C = S(0);
    if (derivatives) B_s = C_s = B_t = C_t = S(0);
    for (int k = 0; k < kSimilarityTerms; ++k) {
      const auto i = static_cast<std::size_t>(k);
      B += S(kPhi1[i]) * q;
      C += S(kPhi1[i]) * c;
      if (derivatives) {
        B_s += S(kPhi1Prime[i]) * q;
        C_s += S(kPhi1Prime[i]) * c;
        B_t += S(kPhi1[i]) * qt;
        C_t += S(kPhi1[i]) * ct;
        const S pt_next = sigma * pt - q - t * qt;
        const S qt_next = pt + sigma * qt;
        ct = sigma * ct + qt;
        pt = pt_next;
        qt = qt_next;
      }
      const S p_next = sigma * p - t * q;
      const S q_next = p + sigma * q;
      c = sigma * c + q;
      p = p_next;
      q = q_next;
    }
  }

  void closed(const RotationCoeffs<S>& k, bool derivatives) {
    const S inv_r2 = S(1) / (sigma * sigma + t);
    const S e = scale, a = k.a, b = k.b;
    const S cos_theta = S(1) - t * b;
    B = (e * (sigma * a - cos_theta) + S(1)) * inv_r2;
    C = (A - e * (a - sigma * b)) * inv_r2;
    if (!derivatives) return;
    const S c = k.c, d4 = k.cosc4();
    B_s = (e * (sigma * a + a - cos_theta) - S(2) * sigma * B) * inv_r2;
    C_s = (A_s - e * (a - (sigma + S(1)) * b) - S(2) * sigma * C) * inv_r2;
    B_t = (S(0.5) * e * (sigma * (c - b) + a) - B) * inv_r2;
    C_t = (-e * (S(0.5) * (c - b) - sigma * (d4 - S(0.5) * c)) - C) * inv_r2;
  }
};

}  // namespace liekit::detail
