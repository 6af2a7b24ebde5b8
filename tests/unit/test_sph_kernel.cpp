/* ----------------------------------------------------------------------
   dmpvalve - unit tests of the Lucy kernel and the Tait equation of state
   (src-plugin/dmp_sph_kernel.h), without a LAMMPS instance.

   The reference values are written out here from the formulas (Lucy 1977,
   Monaghan 1994) rather than taken from the header, so that a wrong
   constant in the header cannot cancel against itself.
------------------------------------------------------------------------- */

#include "dmp_sph_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace DMP = LAMMPS_NS::DMP;

namespace {

const double PI = 3.14159265358979323846;

// support radii of the size the inputs use, and one far from it, so a
// wrong power of h cannot pass by accident at h ~ 1
const double HS[] = {2.5e-4, 1.0, 3.7};

// composite Simpson rule on [a, b] with n (even) intervals; for the
// piecewise polynomial integrands below it is exact to round-off when the
// support radius lies on a node
double simpson(const std::function<double(double)> &g, double a, double b, int n)
{
  const double dr = (b - a) / n;
  double sum = g(a) + g(b);
  for (int k = 1; k < n; k++) sum += ((k % 2) ? 4.0 : 2.0) * g(a + k * dr);
  return sum * dr / 3.0;
}

}    // namespace

/* ----------------------------------------------------------------------
   normalisation: integrating over 1.5 h (not just h) also catches a kernel
   that does not vanish beyond its support
------------------------------------------------------------------------- */

TEST(LucyKernel, Normalised2D)
{
  for (double h : HS) {
    const double integral = simpson(
        [h](double r) {
          return 2.0 * PI * r * DMP::lucy_w(2, r, h);
        },
        0.0, 1.5 * h, 3000);
    EXPECT_NEAR(integral, 1.0, 1e-6) << "h = " << h;
  }
}

TEST(LucyKernel, Normalised3D)
{
  for (double h : HS) {
    const double integral = simpson(
        [h](double r) {
          return 4.0 * PI * r * r * DMP::lucy_w(3, r, h);
        },
        0.0, 1.5 * h, 3000);
    EXPECT_NEAR(integral, 1.0, 1e-6) << "h = " << h;
  }
}

// the 2D integral once more as a genuine area integral over a Cartesian
// grid, so the test does not rely on the radial reduction being right
TEST(LucyKernel, Normalised2DCartesian)
{
  const double h = 2.5e-4;
  const int n = 1000;    // cells per side of the square [-h, h]^2
  const double dx = 2.0 * h / n;
  double sum = 0.0;
  for (int a = 0; a < n; a++)
    for (int b = 0; b < n; b++) {
      const double x = -h + (a + 0.5) * dx, y = -h + (b + 0.5) * dx;
      sum += DMP::lucy_w(2, std::sqrt(x * x + y * y), h);
    }
  // midpoint rule with a kink at r = h: O(dx^2) accurate, ~1e-7 here
  EXPECT_NEAR(sum * dx * dx, 1.0, 1e-6);
}

TEST(LucyKernel, PeakAndSupport)
{
  for (int dim : {2, 3}) {
    for (double h : HS) {
      const double peak = (dim == 2) ? 5.0 / (PI * h * h) : 105.0 / (16.0 * PI * h * h * h);
      EXPECT_NEAR(DMP::lucy_w(dim, 0.0, h), peak, 1e-14 * peak) << "dim " << dim << " h " << h;
      EXPECT_NEAR(DMP::lucy_norm(dim, h), peak, 1e-14 * peak) << "dim " << dim << " h " << h;
      EXPECT_EQ(DMP::lucy_w(dim, h, h), 0.0) << "dim " << dim << " h " << h;
      EXPECT_EQ(DMP::lucy_w(dim, 1.001 * h, h), 0.0) << "dim " << dim << " h " << h;
      EXPECT_EQ(DMP::lucy_w(dim, 10.0 * h, h), 0.0) << "dim " << dim << " h " << h;
      EXPECT_EQ(DMP::lucy_dwdr_over_r(dim, h, h), 0.0) << "dim " << dim << " h " << h;
      EXPECT_EQ(DMP::lucy_dwdr_over_r(dim, 2.0 * h, h), 0.0) << "dim " << dim << " h " << h;
      // positive and monotonically decreasing inside the support
      double prev = DMP::lucy_w(dim, 0.0, h);
      for (int k = 1; k < 100; k++) {
        const double w = DMP::lucy_w(dim, 0.01 * k * h, h);
        EXPECT_GT(w, 0.0);
        EXPECT_LT(w, prev);
        prev = w;
      }
    }
  }
}

/* ----------------------------------------------------------------------
   gradient: r * (1/r) dW/dr against a central difference of W
------------------------------------------------------------------------- */

TEST(LucyKernel, GradientMatchesFiniteDifference)
{
  for (int dim : {2, 3}) {
    for (double h : HS) {
      const double eps = 1e-5 * h;
      for (int k = 1; k <= 9; k++) {
        const double r = 0.1 * k * h;
        const double fd =
            (DMP::lucy_w(dim, r + eps, h) - DMP::lucy_w(dim, r - eps, h)) / (2.0 * eps);
        const double an = DMP::lucy_dwdr_over_r(dim, r, h) * r;
        EXPECT_LT(an, 0.0);
        EXPECT_NEAR(an, fd, 1e-6 * std::fabs(fd))
            << "dim " << dim << " h " << h << " r/h " << r / h;
      }
    }
  }
}

TEST(LucyKernel, GradientPrefactor)
{
  for (double h : HS) {
    const double h6 = std::pow(h, 6), h7 = std::pow(h, 7);
    const double c2 = -60.0 / (PI * h6);
    const double c3 = -315.0 / (4.0 * PI * h7);
    EXPECT_NEAR(DMP::lucy_gradfac(2, h), c2, 1e-13 * std::fabs(c2)) << "h = " << h;
    EXPECT_NEAR(DMP::lucy_gradfac(3, h), c3, 1e-13 * std::fabs(c3)) << "h = " << h;
    for (double q : {0.0, 0.25, 0.5, 0.99}) {
      const double d = h - q * h;
      EXPECT_NEAR(DMP::lucy_dwdr_over_r(2, q * h, h), c2 * d * d, 1e-13 * std::fabs(c2) * h * h)
          << "h = " << h << " q = " << q;
      EXPECT_NEAR(DMP::lucy_dwdr_over_r(3, q * h, h), c3 * d * d, 1e-13 * std::fabs(c3) * h * h)
          << "h = " << h << " q = " << q;
    }
  }
}

/* ----------------------------------------------------------------------
   Tait equation of state, p = B [(rho/rho0)^7 - 1], B = c0^2 rho0 / 7
------------------------------------------------------------------------- */

TEST(Tait, RestDensityHasZeroPressure)
{
  for (double rho0 : {1.0, 1000.0, 1056.0}) {
    for (double c0 : {1.0, 10.0, 1480.0}) {
      const double b = DMP::tait_b(rho0, c0);
      EXPECT_NEAR(b, c0 * c0 * rho0 / 7.0, 1e-14 * c0 * c0 * rho0) << rho0 << " " << c0;
      EXPECT_EQ(DMP::tait_pressure(rho0, rho0, b), 0.0) << rho0 << " " << c0;
    }
  }
}

TEST(Tait, MatchesPowerLaw)
{
  const double rho0 = 1000.0, c0 = 10.0;
  const double b = DMP::tait_b(rho0, c0);
  for (double rho : {900.0, 990.0, 1001.0, 1100.0}) {
    const double ref = c0 * c0 * rho0 / 7.0 * (std::pow(rho / rho0, 7.0) - 1.0);
    EXPECT_NEAR(DMP::tait_pressure(rho, rho0, b), ref, 1e-12 * std::fabs(ref)) << rho;
  }
  // compression gives positive pressure, expansion negative
  EXPECT_GT(DMP::tait_pressure(1010.0, rho0, b), 0.0);
  EXPECT_LT(DMP::tait_pressure(990.0, rho0, b), 0.0);
}

// c0 must be the sound speed at rest: dp/drho (rho0) = c0^2
TEST(Tait, SoundSpeedAtRestDensity)
{
  for (double rho0 : {1.0, 1000.0, 1056.0}) {
    for (double c0 : {1.0, 10.0, 1480.0}) {
      const double b = DMP::tait_b(rho0, c0);
      const double eps = 1e-6 * rho0;
      const double dpdrho =
          (DMP::tait_pressure(rho0 + eps, rho0, b) - DMP::tait_pressure(rho0 - eps, rho0, b)) /
          (2.0 * eps);
      EXPECT_NEAR(dpdrho, c0 * c0, 1e-6 * c0 * c0) << "rho0 " << rho0 << " c0 " << c0;
    }
  }
}
