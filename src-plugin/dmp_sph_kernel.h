/* -*- c++ -*- ----------------------------------------------------------
   dmpvalve - Discrete Multiphysics styles for LAMMPS
   Lucy kernel and Tait equation of state shared by the dmp SPH styles.

   Kept free of LAMMPS types so the unit tests can check normalisation and
   gradients without a LAMMPS instance. Formulas: Lucy (1977); Monaghan
   (1994) for the Tait form; Baksamawi et al. (2021) eqs. (1)-(4).
------------------------------------------------------------------------- */

#ifndef DMP_SPH_KERNEL_H
#define DMP_SPH_KERNEL_H

#include <cmath>

namespace LAMMPS_NS {
namespace DMP {

  static constexpr double PI = 3.14159265358979323846;

  // Lucy kernel with h = SUPPORT radius (W = 0 for r >= h), as in LAMMPS's
  // SPH package: W(q) = s (1 + 3q)(1 - q)^3, q = r/h.
  inline double lucy_norm(int dim, double h)
  {
    return (dim == 2) ? 5.0 / (PI * h * h) : 105.0 / (16.0 * PI * h * h * h);
  }

  inline double lucy_w(int dim, double r, double h)
  {
    if (r >= h) return 0.0;
    const double q = r / h;
    const double omq = 1.0 - q;
    return lucy_norm(dim, h) * (1.0 + 3.0 * q) * omq * omq * omq;
  }

  // Prefactor c of (1/r) dW/dr = c (h - r)^2, the form the force loop uses
  // because it avoids dividing by r: dW/dr = -12 s q (1-q)^2 / h.
  inline double lucy_gradfac(int dim, double h)
  {
    const double h2 = h * h;
    return (dim == 2) ? -60.0 / (PI * h2 * h2 * h2) : -315.0 / (4.0 * PI * h2 * h2 * h2 * h);
  }

  inline double lucy_dwdr_over_r(int dim, double r, double h)
  {
    if (r >= h) return 0.0;
    const double d = h - r;
    return lucy_gradfac(dim, h) * d * d;
  }

  // Tait equation of state with exponent 7: p = B [(rho/rho0)^7 - 1],
  // B = c0^2 rho0 / 7, so that c0 is the sound speed at rho0.
  inline double tait_b(double rho0, double c0)
  {
    return c0 * c0 * rho0 / 7.0;
  }

  inline double tait_pressure(double rho, double rho0, double b)
  {
    const double s = rho / rho0;
    const double s3 = s * s * s;
    return b * (s3 * s3 * s - 1.0);
  }

}    // namespace DMP
}    // namespace LAMMPS_NS

#endif
