// Weighted linear least squares and the fits of physics.md §10.
#include "spinshear/analysis/fits.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "spinshear/engine/random.hpp"

namespace sa = spinshear::analysis;

TEST(LinearFit, StraightLineThroughThreePointsByHand) {
  // x = −1, 0, 1; y = 1, 2, 4; all errors 0.5. With Σx = 0: intercept = ȳ = 7/3,
  // slope = Σxy/Σx² = 3/2; cov = σ² (XᵀX)⁻¹ = 0.25 diag(1/3, 1/2).
  // Residuals 1/6, −1/3, 1/6 ⇒ χ² = (1/36 + 1/9 + 1/36)/0.25 = 2/3, dof = 1.
  const std::vector<sa::MeasuredPoint> points{{-1.0, 1.0, 0.5}, {0.0, 2.0, 0.5}, {1.0, 4.0, 0.5}};
  const sa::StraightLineFit line = sa::fit_straight_line(points);
  EXPECT_NEAR(line.intercept, 7.0 / 3.0, 1e-14);
  EXPECT_NEAR(line.slope, 1.5, 1e-14);
  EXPECT_NEAR(line.intercept_error, 0.5 / std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(line.slope_error, 0.5 / std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(line.fit.chi_squared, 2.0 / 3.0, 1e-13);
  EXPECT_EQ(line.fit.degrees_of_freedom, 1u);
  EXPECT_TRUE(line.fit.weighted);
  EXPECT_FALSE(line.fit.errors_scaled);
  EXPECT_NEAR(line.fit.covariance_at(0, 1), 0.0, 1e-15);

  // Requested scaling multiplies the covariance by χ²/dof = 2/3.
  const sa::StraightLineFit scaled =
      sa::fit_straight_line(points, sa::ErrorScaling::reduced_chi_squared);
  EXPECT_TRUE(scaled.fit.errors_scaled);
  EXPECT_NEAR(scaled.slope_error, 0.5 / std::sqrt(2.0) * std::sqrt(2.0 / 3.0), 1e-14);
}

TEST(LinearFit, DissipationFitRecoversKnownCoefficients) {
  // Φ̃ = A + B r² with A = 3.2, B = 4.1 on r ∈ [−1, 0], Gaussian noise of known, varying σ_i.
  const double A = 3.2, B = 4.1;
  spinshear::engine::Random random(2024, 1);
  std::vector<sa::MeasuredPoint> points;
  for (int i = 0; i <= 20; ++i) {
    const double r = -0.05 * i;
    const double sigma = 0.02 * (1.0 + std::abs(r));
    points.push_back({r, A + B * r * r + sigma * random.normal(), sigma});
  }
  const sa::ConstantPlusSquareFit fit = sa::fit_dissipation_vs_mismatch(points);
  EXPECT_NEAR(fit.A, A, 3.0 * fit.A_error);
  EXPECT_NEAR(fit.B, B, 3.0 * fit.B_error);
  EXPECT_EQ(fit.fit.degrees_of_freedom, 19u);
  // χ² of 19 degrees of freedom: mean 19, standard deviation √38 ≈ 6.2.
  EXPECT_GT(fit.fit.chi_squared, 19.0 - 4.0 * std::sqrt(38.0));
  EXPECT_LT(fit.fit.chi_squared, 19.0 + 4.0 * std::sqrt(38.0));

  // The reported errors are the covariance (XᵀWX)⁻¹, computed here independently with Eigen.
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d row(1.0, p.x * p.x);
    normal += row * row.transpose() / (p.error * p.error);
  }
  const Eigen::Matrix2d covariance = normal.inverse();
  EXPECT_NEAR(fit.A_error, std::sqrt(covariance(0, 0)), 1e-12);
  EXPECT_NEAR(fit.B_error, std::sqrt(covariance(1, 1)), 1e-12);
  EXPECT_NEAR(fit.fit.covariance_at(0, 1), covariance(0, 1), 1e-12);
}

TEST(LinearFit, SigmaPlusAndSigmaMinusDirectFits) {
  // σ̃_+ = A_+ + B_+ r², σ̃_− = A_− r with A_+ = 1.1, B_+ = 0.6, A_− = 0.45.
  const double A_plus = 1.1, B_plus = 0.6, A_minus = 0.45;
  spinshear::engine::Random random(99, 2);
  std::vector<sa::MeasuredPoint> plus, minus;
  double sum_r2_over_s2 = 0.0;
  for (int i = 0; i <= 15; ++i) {
    const double r = -0.04 * i;
    const double sigma = 0.005;
    plus.push_back({r, A_plus + B_plus * r * r + sigma * random.normal(), sigma});
    minus.push_back({r, A_minus * r + sigma * random.normal(), sigma});
    sum_r2_over_s2 += r * r / (sigma * sigma);
  }
  const sa::ConstantPlusSquareFit plus_fit = sa::fit_sigma_plus_vs_mismatch(plus);
  EXPECT_NEAR(plus_fit.A, A_plus, 3.0 * plus_fit.A_error);
  EXPECT_NEAR(plus_fit.B, B_plus, 3.0 * plus_fit.B_error);
  const sa::ProportionalFit minus_fit = sa::fit_sigma_minus_vs_mismatch(minus);
  EXPECT_NEAR(minus_fit.slope, A_minus, 3.0 * minus_fit.slope_error);
  // One parameter through the origin: error 1/√(Σ r²/σ²).
  EXPECT_NEAR(minus_fit.slope_error, 1.0 / std::sqrt(sum_r2_over_s2), 1e-12);
  EXPECT_EQ(minus_fit.fit.degrees_of_freedom, 15u);
}

TEST(LinearFit, ScalingByReducedChiSquaredRepairsOverstatedErrors) {
  // True noise 0.01 but error bars claimed as 0.1: unscaled errors are 10× too large,
  // scaled ones are multiplied by √(χ²/dof) ≈ 1/10.
  spinshear::engine::Random random(5, 3);
  std::vector<sa::MeasuredPoint> points;
  for (int i = 0; i < 40; ++i) {
    const double x = 0.025 * i;
    points.push_back({x, 0.5 + 2.0 * x + 0.01 * random.normal(), 0.1});
  }
  const sa::StraightLineFit raw = sa::fit_straight_line(points);
  const sa::StraightLineFit scaled =
      sa::fit_straight_line(points, sa::ErrorScaling::reduced_chi_squared);
  EXPECT_NEAR(scaled.slope_error, raw.slope_error * std::sqrt(raw.fit.reduced_chi_squared()),
              1e-14);
  EXPECT_LT(raw.fit.reduced_chi_squared(), 0.03);  // ≈ 0.01
  EXPECT_NEAR(scaled.slope, 2.0, 3.0 * scaled.slope_error);
  EXPECT_LT(scaled.slope_error, 0.2 * raw.slope_error);
}

TEST(LinearFit, MissingErrorBarsFallBackToAnUnweightedFit) {
  // x = 0..4, y = 1, 3, 4, 8, 9 (one error bar missing). Unweighted line:
  // x̄ = 2, ȳ = 5, Sxx = 10, Sxy = (−2)(−4) + (−1)(−2) + 0 + 1·3 + 2·4 = 21 ⇒ slope 2.1, intercept
  // 0.8; residuals 0.2, 0.1, −1.0, 0.9, −0.2 ⇒ RSS = 1.9, s² = RSS/3, se(slope) = √(s²/Sxx).
  const std::vector<sa::MeasuredPoint> points{
      {0.0, 1.0, 0.1}, {1.0, 3.0, 0.1}, {2.0, 4.0, 0.0}, {3.0, 8.0, 0.1}, {4.0, 9.0, 0.1}};
  const sa::StraightLineFit line = sa::fit_straight_line(points);
  EXPECT_FALSE(line.fit.weighted);
  EXPECT_TRUE(line.fit.errors_scaled);
  EXPECT_FALSE(line.fit.note.empty());
  EXPECT_NEAR(line.slope, 2.1, 1e-13);
  EXPECT_NEAR(line.intercept, 0.8, 1e-13);
  EXPECT_NEAR(line.fit.chi_squared, 1.9, 1e-12);
  EXPECT_NEAR(line.slope_error, std::sqrt(1.9 / 3.0 / 10.0), 1e-13);
}

TEST(LinearFit, RejectsUnderdeterminedAndDegenerateFits) {
  EXPECT_THROW(sa::fit_straight_line({{1.0, 2.0, 0.1}}), std::invalid_argument);
  // All x equal: intercept and slope cannot be told apart.
  EXPECT_THROW(sa::fit_straight_line({{1.0, 2.0, 0.1}, {1.0, 2.1, 0.1}, {1.0, 1.9, 0.1}}),
               std::invalid_argument);
  EXPECT_THROW(sa::fit_straight_line({{0.0, NAN, 0.1}, {1.0, 2.1, 0.1}}), std::invalid_argument);
}

TEST(LinearFit, ExactFitWithoutDegreesOfFreedom) {
  // Two points, two parameters: weighted errors still come from the covariance; the
  // unweighted fallback has no residual scatter to estimate them and reports NaN.
  const sa::StraightLineFit weighted = sa::fit_straight_line({{0.0, 1.0, 0.1}, {1.0, 3.0, 0.1}});
  EXPECT_NEAR(weighted.slope, 2.0, 1e-14);
  EXPECT_NEAR(weighted.slope_error, 0.1 * std::sqrt(2.0), 1e-14);
  EXPECT_EQ(weighted.fit.degrees_of_freedom, 0u);
  const sa::StraightLineFit unweighted = sa::fit_straight_line({{0.0, 1.0, 0.0}, {1.0, 3.0, 0.0}});
  EXPECT_NEAR(unweighted.slope, 2.0, 1e-14);
  EXPECT_TRUE(std::isnan(unweighted.slope_error));
  EXPECT_FALSE(unweighted.fit.note.empty());
}
