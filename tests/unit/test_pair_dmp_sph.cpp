/* ----------------------------------------------------------------------
   dmpvalve - unit tests of pair_style dmp/sph in an in-process LAMMPS:
   momentum conservation, a two-particle case against the equations of
   the pair's header comment, newton on/off agreement, and the error
   messages of malformed input (as death tests: Debian's LAMMPS has no
   exceptions, an error ends the process with exit code 1).
------------------------------------------------------------------------- */

#include "lammps_fixture.h"

#include "atom.h"
#include "compute.h"
#include "fmt/format.h"
#include "force.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

using namespace DMPTest;
using LAMMPS_NS::tagint;

namespace {

const double PI = 3.14159265358979323846;

// the two coefficient sets of the tests: one line for all pairs (the
// "uniform" loop), or per type with a cross pair that differs in h and mu
// from both types (the per-pair lookup loop)
struct Coeff {
  double rho0, c0, mu, h;
};
const Coeff UNI = {1000.0, 10.0, 1.0e-3, 2.5e-4};
const Coeff T11 = {1000.0, 10.0, 1.0e-3, 2.5e-4};
const Coeff T22 = {1200.0, 12.0, 3.0e-3, 3.0e-4};
const Coeff T12 = {1000.0, 10.0, 2.0e-3, 2.75e-4};

std::vector<std::string> coeff_commands(bool uniform)
{
  if (uniform) return {"pair_coeff * * 1000 10 1e-3 2.5e-4"};
  return {"pair_coeff 1 1 1000 10 1e-3 2.5e-4", "pair_coeff 2 2 1200 12 3e-3 3e-4",
          "pair_coeff 1 2 1000 10 2e-3 2.75e-4"};
}

const Coeff &coeff_of(bool uniform, int ti, int tj)
{
  if (uniform) return UNI;
  if (ti != tj) return T12;
  return (ti == 1) ? T11 : T22;
}

// lattice spacing and per-type masses (rho0 dx^dim, type 2 heavier so that
// m_i != m_j pairs are exercised)
const double DX = 1.0e-4;
double mass_of(int dim, int type)
{
  const double m = 1000.0 * std::pow(DX, dim);
  return (type == 1) ? m : 1.2 * m;
}

std::string g17(double v)
{
  return fmt::format("{:.17g}", v);
}

// box and per-atom SPH state; no atoms, masses or pair style yet
void make_box(LammpsInstance &L, int dim, bool newton, bool periodic)
{
  L.commands({"units si", fmt::format("dimension {}", dim), "atom_style atomic",
              "atom_modify map array", newton ? "newton on" : "newton off",
              periodic ? "boundary p p p" : "boundary f f p",
              dim == 2 ? "lattice sq 1e-4" : "lattice sc 1e-4",
              dim == 2 ? "region box block 0 12 0 12 -0.5 0.5" : "region box block 0 7 0 7 0 7",
              "create_box 2 box", SPH_STATE_FIX});
}

/* ----------------------------------------------------------------------
   a perturbed lattice, 30% type 2, densities around each type's rho0
   (pressure = true) or exactly at it (only viscous forces), velocities
   of order 1 m/s. With mirror, type 1 is fluid (fix dmp/sph) and type 2
   wall (fix dmp/sph stationary) under pair_style dmp/sph noslip mirror.
------------------------------------------------------------------------- */

struct Bulk {
  int dim;
  bool newton;
  bool uniform;
  bool pressure;
  bool mirror;
};

std::string bulk_name(const Bulk &c)
{
  return fmt::format("{}d_{}_{}_{}{}", c.dim, c.newton ? "newton" : "nonewton",
                     c.uniform ? "uniform" : "pertype", c.pressure ? "pressure" : "viscous",
                     c.mirror ? "_mirror" : "");
}

// gtest prints parameters of failed tests; a name beats a byte dump
void PrintTo(const Bulk &c, std::ostream *os)
{
  *os << bulk_name(c);
}

void build_bulk(LammpsInstance &L, const Bulk &c, const std::vector<std::string> &extra = {})
{
  make_box(L, c.dim, c.newton, true);
  L.commands({"create_atoms 1 box",
              fmt::format("displace_atoms all random 2e-5 2e-5 {} 12345 units box",
                          c.dim == 3 ? "2e-5" : "0"),
              "set type 1 type/fraction 2 0.3 4321",
              fmt::format("mass 1 {}", g17(mass_of(c.dim, 1))),
              fmt::format("mass 2 {}", g17(mass_of(c.dim, 2))),
              c.mirror ? "pair_style dmp/sph noslip mirror" : "pair_style dmp/sph"});
  L.commands(coeff_commands(c.uniform));
  L.command("neighbor 5e-5 bin");
  if (c.mirror)
    L.commands({"group fluid type 1", "group wall type 2", "fix sph fluid dmp/sph",
                "fix wall wall dmp/sph stationary", "timestep 1e-6"});
  L.commands(extra);
  const bool uniform = c.uniform, pressure = c.pressure;
  const int dim = c.dim;
  L.set_state([=](tagint tag, int type, double &rho, double *v) {
    const double rho0 = coeff_of(uniform, type, type).rho0;
    rho = pressure ? rho0 * (1.0 + 0.01 * hash_unit(tag, 0)) : rho0;
    v[0] = hash_unit(tag, 1);
    v[1] = hash_unit(tag, 2);
    v[2] = (dim == 3) ? hash_unit(tag, 3) : 0.0;
  });
  L.command("run 0");
}

}    // namespace

/* ----------------------------------------------------------------------
   every pair force enters i and j with opposite signs, so the total force
   vanishes to round-off; a wrong sign or a one-sided term (say mu_ij
   taken from type i only, or the newton-off branch skipping f[j]) breaks it
------------------------------------------------------------------------- */

class PairMomentum : public ::testing::TestWithParam<Bulk> {};

TEST_P(PairMomentum, TotalForceVanishes)
{
  LammpsInstance L;
  const Bulk c = GetParam();
  build_bulk(L, c);

  const ResultByTag res = L.results();
  ASSERT_GT(res.size(), 100u);
  double sum[3] = {0.0, 0.0, 0.0}, abssum[3] = {0.0, 0.0, 0.0}, drho_abs = 0.0;
  for (const auto &kv : res) {
    for (int d = 0; d < 3; d++) {
      sum[d] += kv.second.f[d];
      abssum[d] += std::fabs(kv.second.f[d]);
    }
    drho_abs += std::fabs(kv.second.drho);
  }
  // the check is empty unless there are forces and a density rate
  for (int d = 0; d < c.dim; d++) {
    ASSERT_GT(abssum[d], 0.0) << "no force in direction " << d;
    EXPECT_LE(std::fabs(sum[d]), 1e-12 * abssum[d])
        << "direction " << d << ": sum " << sum[d] << ", sum of |f| " << abssum[d];
  }
  EXPECT_GT(drho_abs, 0.0);
  if (c.dim == 2) { EXPECT_EQ(abssum[2], 0.0) << "a 2D run must not produce z forces"; }
}

static std::vector<Bulk> all_bulk()
{
  std::vector<Bulk> out;
  for (int dim : {2, 3})
    for (bool newton : {true, false})
      for (bool uniform : {true, false})
        for (bool pressure : {true, false}) out.push_back({dim, newton, uniform, pressure, false});
  // the mirror walls' velocities are built in a separate pass (with its
  // own reverse communication), so they get the same checks
  for (int dim : {2, 3})
    for (bool newton : {true, false}) out.push_back({dim, newton, false, true, true});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Bulk, PairMomentum, ::testing::ValuesIn(all_bulk()),
                         [](const ::testing::TestParamInfo<Bulk> &info) {
                           return bulk_name(info.param);
                         });

/* ----------------------------------------------------------------------
   newton on (one evaluation per pair, ghost contributions sent back by
   reverse communication) and newton off (pairs across the periodic
   boundary evaluated on both sides) must give the same forces and drho
------------------------------------------------------------------------- */

class PairNewton : public ::testing::TestWithParam<Bulk> {};

TEST_P(PairNewton, OnAndOffAgree)
{
  Bulk c = GetParam();
  LammpsInstance on, off;
  c.newton = true;
  build_bulk(on, c);
  c.newton = false;
  build_bulk(off, c);
  const ResultByTag a = on.results(), b = off.results();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);

  // compare against the largest magnitude: a per-atom relative test would
  // be dominated by atoms whose pair forces happen to nearly cancel
  double fmax = 0.0, dmax = 0.0;
  for (const auto &kv : a) {
    for (int d = 0; d < 3; d++) fmax = std::max(fmax, std::fabs(kv.second.f[d]));
    dmax = std::max(dmax, std::fabs(kv.second.drho));
  }
  ASSERT_GT(fmax, 0.0);
  ASSERT_GT(dmax, 0.0);

  int bad = 0;
  for (const auto &kv : a) {
    const auto it = b.find(kv.first);
    ASSERT_NE(it, b.end()) << "atom " << kv.first << " missing with newton off";
    const AtomResult &ra = kv.second, &rb = it->second;
    for (int d = 0; d < 3; d++) {
      ASSERT_EQ(ra.x[d], rb.x[d]) << "atom " << kv.first << ": the two runs differ in positions";
      if (std::fabs(ra.f[d] - rb.f[d]) > 1e-12 * fmax && bad++ < 10)
        ADD_FAILURE() << "atom " << kv.first << " f[" << d << "]: newton on " << ra.f[d] << ", off "
                      << rb.f[d];
    }
    if (std::fabs(ra.drho - rb.drho) > 1e-12 * dmax && bad++ < 10)
      ADD_FAILURE() << "atom " << kv.first << " drho: newton on " << ra.drho << ", off " << rb.drho;
  }
  EXPECT_EQ(bad, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Bulk, PairNewton,
    ::testing::Values(Bulk{2, true, true, true, false}, Bulk{2, true, false, true, false},
                      Bulk{3, true, true, true, false}, Bulk{3, true, false, true, false},
                      Bulk{2, true, false, true, true}, Bulk{3, true, false, true, true}),
    [](const ::testing::TestParamInfo<Bulk> &info) {
      return fmt::format("{}d_{}{}", info.param.dim, info.param.uniform ? "uniform" : "pertype",
                         info.param.mirror ? "_mirror" : "");
    });

/* ----------------------------------------------------------------------
   "noslip plain" is the default, and a later pair_style line without the
   keyword resets it: same forces and drho, bit for bit
------------------------------------------------------------------------- */

TEST(PairNoslip, PlainIsDefault)
{
  const Bulk c = {2, true, false, true, false};
  LammpsInstance ref, plain, reset;
  build_bulk(ref, c);
  build_bulk(plain, c, {"pair_style dmp/sph noslip plain"});
  build_bulk(reset, c, {"pair_style dmp/sph noslip mirror", "pair_style dmp/sph"});
  const ResultByTag a = ref.results(), b = plain.results(), d = reset.results();
  ASSERT_GT(a.size(), 100u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), d.size());
  for (const auto &kv : a) {
    for (int k = 0; k < 3; k++) {
      EXPECT_EQ(kv.second.f[k], b.at(kv.first).f[k]) << "atom " << kv.first;
      EXPECT_EQ(kv.second.f[k], d.at(kv.first).f[k]) << "atom " << kv.first;
    }
    EXPECT_EQ(kv.second.drho, b.at(kv.first).drho) << "atom " << kv.first;
    EXPECT_EQ(kv.second.drho, d.at(kv.first).drho) << "atom " << kv.first;
  }
}

/* ----------------------------------------------------------------------
   per-atom virial (compute stress/atom) must sum to the global virial,
   also with newton on, where the global virial comes from fdotr and the
   per-pair tally is still needed for the per-atom one
------------------------------------------------------------------------- */

class PairVirial : public ::testing::TestWithParam<bool> {};

TEST_P(PairVirial, PerAtomSumsToGlobal)
{
  const Bulk c = {2, GetParam(), false, true, false};
  LammpsInstance L;
  // thermo on step 0 needs both the global pressure and the reduced
  // per-atom stress, so the setup force call is asked for both
  build_bulk(L, c,
             {"compute s all stress/atom NULL virial",
              "compute r all reduce sum c_s[1] c_s[2] c_s[4]",
              "thermo_style custom step press c_r[1] c_r[2] c_r[3]"});
  auto *modify = L.lmp->modify;
  const int ir = modify->find_compute("r");
  ASSERT_GE(ir, 0);
  const double *sum = modify->compute[ir]->vector;
  const double *virial = L.lmp->force->pair->virial;
  // stress/atom = -virial (nktv2p = 1 in si); components xx, yy, xy
  const int comp[3] = {0, 1, 3};
  for (int k = 0; k < 3; k++) {
    ASSERT_NE(virial[comp[k]], 0.0);
    EXPECT_NEAR(-sum[k], virial[comp[k]], 1e-10 * std::fabs(virial[comp[k]]))
        << "component " << comp[k];
  }
}

INSTANTIATE_TEST_SUITE_P(Bulk, PairVirial, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool> &info) {
                           return std::string(info.param ? "newton" : "nonewton");
                         });

/* ----------------------------------------------------------------------
   two particles, force and drho by hand from the header's equations:
     f_i    = -m_i m_j (p_i/rho_i^2 + p_j/rho_j^2) F r_ij
              + 2 mu_ij m_i m_j / (rho_i rho_j) F v_ij
     drho_i = m_j (v_ij . r_ij) F
   F = (1/r) dW/dr = -60/pi (h-r)^2/h^6 (2D), -315/(4 pi) (h-r)^2/h^7 (3D);
   p from each atom's own type, mu_ij and h from the I J pair. Without a
   fix dmp/sph every atom enters with its velocity v.
   With noslip mirror, atom 1 is fluid and atom 2 a wall particle: the
   wall's only fluid neighbour is atom 1, so its Shepard-interpolated fluid
   velocity is v_1 and it enters the viscous term with u_2 = 2 v_2 - v_1,
   i.e. v_ij there is 2 (v_1 - v_2); the continuity term keeps v_1 - v_2.
------------------------------------------------------------------------- */

struct TwoBody {
  const char *name;
  int dim;
  bool uniform;
  int type[2];
  double x[2][3];
  double v[2][3];
  double rho[2];
  bool newton;
  bool mirror;
  double core;    // pair_style keyword 'core' (fraction of h); 0: none
};

void PrintTo(const TwoBody &c, std::ostream *os)
{
  *os << c.name;
}

class PairTwoBody : public ::testing::TestWithParam<TwoBody> {};

TEST_P(PairTwoBody, MatchesHandCalculation)
{
  const TwoBody c = GetParam();
  LammpsInstance L;
  make_box(L, c.dim, c.newton, false);
  for (int k = 0; k < 2; k++)
    L.command(fmt::format("create_atoms {} single {} {} {} units box", c.type[k], g17(c.x[k][0]),
                          g17(c.x[k][1]), g17(c.x[k][2])));
  const std::string core = c.core > 0.0 ? fmt::format(" core {}", g17(c.core)) : "";
  L.commands({fmt::format("mass 1 {}", g17(mass_of(c.dim, 1))),
              fmt::format("mass 2 {}", g17(mass_of(c.dim, 2))),
              (c.mirror ? "pair_style dmp/sph noslip mirror" : "pair_style dmp/sph") + core});
  L.commands(coeff_commands(c.uniform));
  L.command("neighbor 5e-5 bin");
  if (c.mirror)
    L.commands({"group fluid id 1", "group wall id 2", "fix sph fluid dmp/sph",
                "fix wall wall dmp/sph stationary", "timestep 1e-6"});
  L.set_state([&](tagint tag, int, double &rho, double *v) {
    for (int d = 0; d < 3; d++) v[d] = c.v[tag - 1][d];
    rho = c.rho[tag - 1];
  });
  L.command("run 0");

  const ResultByTag res = L.results();
  ASSERT_EQ(res.size(), 2u);
  const AtomResult &a = res.at(1), &b = res.at(2);
  for (int d = 0; d < 3; d++) {
    ASSERT_EQ(a.x[d], c.x[0][d]);
    ASSERT_EQ(b.x[d], c.x[1][d]);
  }

  // the hand calculation, written out independently of dmp_sph_kernel.h
  const Coeff &pc = coeff_of(c.uniform, c.type[0], c.type[1]);
  double p[2], m[2];
  for (int k = 0; k < 2; k++) {
    const Coeff &tc = coeff_of(c.uniform, c.type[k], c.type[k]);
    p[k] = tc.c0 * tc.c0 * tc.rho0 / 7.0 * (std::pow(c.rho[k] / tc.rho0, 7.0) - 1.0);
    m[k] = mass_of(c.dim, c.type[k]);
  }
  double rij[3], vij[3], rsq = 0.0, vdotr = 0.0;
  for (int d = 0; d < 3; d++) {
    rij[d] = c.x[0][d] - c.x[1][d];
    vij[d] = c.v[0][d] - c.v[1][d];
    rsq += rij[d] * rij[d];
    vdotr += vij[d] * rij[d];
  }
  const double r = std::sqrt(rsq), h = pc.h;
  double F = 0.0;
  if (r < h)
    F = (c.dim == 2) ? -60.0 / PI * (h - r) * (h - r) / std::pow(h, 6)
                     : -315.0 / (4.0 * PI) * (h - r) * (h - r) / std::pow(h, 7);
  const double press = -m[0] * m[1] * (p[0] / (c.rho[0] * c.rho[0]) + p[1] / (c.rho[1] * c.rho[1]));
  const double visc = 2.0 * pc.mu * m[0] * m[1] / (c.rho[0] * c.rho[1]);
  const double vfac = c.mirror ? 2.0 : 1.0;
  // the core: k (rc - r) along r_ij inside rc = core h, k = (c0/h)^2 m_i m_j/(m_i + m_j)
  // with c0 the larger of the two types' sound speeds
  double fcore = 0.0;
  if (c.core > 0.0 && r < c.core * h) {
    const double c0 = std::max(coeff_of(c.uniform, c.type[0], c.type[0]).c0,
                               coeff_of(c.uniform, c.type[1], c.type[1]).c0);
    const double k = (c0 / h) * (c0 / h) * m[0] * m[1] / (m[0] + m[1]);
    fcore = k * (c.core * h - r) / r;
  }
  double fexp[3], fscale = 0.0;
  for (int d = 0; d < 3; d++) {
    fexp[d] = press * F * rij[d] + visc * F * vfac * vij[d] + fcore * rij[d];
    fscale += fexp[d] * fexp[d];
  }
  fscale = std::sqrt(fscale);
  const double drho_exp[2] = {m[1] * vdotr * F, m[0] * vdotr * F};

  if (r >= h) {
    // outside the support nothing may act
    for (int d = 0; d < 3; d++) {
      EXPECT_EQ(a.f[d], 0.0);
      EXPECT_EQ(b.f[d], 0.0);
    }
    EXPECT_EQ(a.drho, 0.0);
    EXPECT_EQ(b.drho, 0.0);
    return;
  }

  ASSERT_GT(fscale, 0.0);
  for (int d = 0; d < 3; d++) {
    EXPECT_NEAR(a.f[d], fexp[d], 1e-12 * fscale) << "atom 1, component " << d;
    EXPECT_NEAR(b.f[d], -fexp[d], 1e-12 * fscale) << "atom 2, component " << d;
  }
  if (vdotr == 0.0) {
    // no relative motion along r_ij (the pressure-only case): no density rate
    EXPECT_EQ(a.drho, 0.0);
    EXPECT_EQ(b.drho, 0.0);
  } else {
    EXPECT_NEAR(a.drho, drho_exp[0], 1e-12 * std::fabs(drho_exp[0]));
    EXPECT_NEAR(b.drho, drho_exp[1], 1e-12 * std::fabs(drho_exp[1]));
  }
}

// velocities of some m/s, so the viscous term is of the same order as the
// pressure term and an error in either shows
static std::vector<TwoBody> all_twobody()
{
  std::vector<TwoBody> out;
  const TwoBody base2 = {"",
                         2,
                         true,
                         {1, 1},
                         {{4.0e-4, 5.0e-4, 0.0}, {5.3e-4, 5.8e-4, 0.0}},
                         {{3.0, -1.5, 0.0}, {-2.0, 4.0, 0.0}},
                         {1010.0, 995.0},
                         true,
                         false};
  const TwoBody base3 = {"",
                         3,
                         true,
                         {1, 1},
                         {{3.0e-4, 3.5e-4, 3.2e-4}, {4.1e-4, 2.9e-4, 4.0e-4}},
                         {{3.0, -1.5, 1.0}, {-2.0, 4.0, -0.5}},
                         {1010.0, 995.0},
                         true,
                         false};
  TwoBody t;
  t = base2, t.name = "2d_uniform_same_type";
  out.push_back(t);
  t = base2, t.name = "2d_uniform_two_types", t.type[1] = 2;
  out.push_back(t);
  t = base2, t.name = "2d_pertype_two_types", t.uniform = false, t.type[1] = 2;
  t.rho[1] = 1190.0;
  out.push_back(t);
  t = base2, t.name = "2d_pertype_type2", t.uniform = false, t.type[0] = t.type[1] = 2;
  t.rho[0] = 1215.0, t.rho[1] = 1190.0;
  out.push_back(t);
  t = base2, t.name = "2d_pertype_two_types_newton_off", t.uniform = false, t.type[1] = 2;
  t.rho[1] = 1190.0, t.newton = false;
  out.push_back(t);
  t = base2, t.name = "2d_viscous_only", t.rho[0] = t.rho[1] = 1000.0;
  out.push_back(t);
  t = base2, t.name = "2d_pressure_only";
  for (auto &vk : t.v) vk[0] = vk[1] = vk[2] = 0.0;
  out.push_back(t);
  // r = 2.6e-4 > h = 2.5e-4 of the 1 1 pair
  t = base2, t.name = "2d_beyond_support", t.x[1][0] = 4.0e-4 + 2.6e-4, t.x[1][1] = 5.0e-4;
  out.push_back(t);
  t = base2, t.name = "2d_mirror_wall", t.uniform = false, t.type[1] = 2, t.mirror = true;
  t.rho[1] = 1190.0;
  out.push_back(t);
  t = base2, t.name = "2d_mirror_wall_newton_off", t.uniform = false, t.type[1] = 2;
  t.rho[1] = 1190.0, t.mirror = true, t.newton = false;
  out.push_back(t);
  // inside the core (r = 0.4 dx, rc = 0.5 dx of the 1 1 pair, 0.55 dx of the 1 2 pair): the
  // core's force on top of pressure and viscosity, unequal masses and sound speeds
  t = base2, t.name = "2d_core_uniform", t.core = 0.2, t.x[1][0] = 4.24e-4, t.x[1][1] = 5.32e-4;
  out.push_back(t);
  t = base2, t.name = "2d_core_pertype_two_types", t.core = 0.2, t.uniform = false;
  t.type[1] = 2, t.rho[1] = 1190.0, t.x[1][0] = 4.24e-4, t.x[1][1] = 5.32e-4;
  out.push_back(t);
  t = base2, t.name = "2d_core_pertype_newton_off", t.core = 0.2, t.uniform = false;
  t.type[1] = 2, t.rho[1] = 1190.0, t.x[1][0] = 4.24e-4, t.x[1][1] = 5.32e-4, t.newton = false;
  out.push_back(t);
  // the core on, the pair outside it: the plain SPH force
  t = base2, t.name = "2d_core_outside", t.core = 0.2;
  out.push_back(t);
  t = base3, t.name = "3d_uniform_same_type";
  out.push_back(t);
  t = base3, t.name = "3d_core_pertype_two_types", t.core = 0.2, t.uniform = false;
  t.type[1] = 2, t.rho[1] = 1190.0, t.x[1][0] = 3.24e-4, t.x[1][1] = 3.74e-4, t.x[1][2] = 3.2e-4;
  out.push_back(t);
  t = base3, t.name = "3d_pertype_two_types", t.uniform = false, t.type[1] = 2;
  t.rho[1] = 1190.0;
  out.push_back(t);
  t = base3, t.name = "3d_pertype_two_types_newton_off", t.uniform = false, t.type[1] = 2;
  t.rho[1] = 1190.0, t.newton = false;
  out.push_back(t);
  t = base3, t.name = "3d_mirror_wall", t.uniform = false, t.type[1] = 2, t.mirror = true;
  t.rho[1] = 1190.0;
  out.push_back(t);
  return out;
}

INSTANTIATE_TEST_SUITE_P(Pair, PairTwoBody, ::testing::ValuesIn(all_twobody()),
                         [](const ::testing::TestParamInfo<TwoBody> &info) {
                           return std::string(info.param.name);
                         });

/* ----------------------------------------------------------------------
   malformed input. The child of each death test redirects the LAMMPS
   screen to stderr just before the failing command, so the regex sees the
   ERROR line; the messages are those of the error->all calls in
   src-plugin, so a generic LAMMPS error (or a crash) does not pass.
------------------------------------------------------------------------- */

class PairDeathTest : public LammpsTest {
 protected:
  // a 2D box with atoms of both types and masses; no pair style yet
  void base(bool with_state = true)
  {
    commands({"units si", "dimension 2", "atom_style atomic", "boundary p p p", "lattice sq 1e-4",
              "region box block 0 6 0 6 -0.5 0.5", "create_box 2 box"});
    if (with_state) command(SPH_STATE_FIX);
    commands({"create_atoms 1 box", "set type 1 type/fraction 2 0.3 4321", "mass * 1e-5",
              "neighbor 5e-5 bin"});
  }
  void with_pair() { commands({"pair_style dmp/sph", "pair_coeff * * 1000 10 1e-3 2.5e-4"}); }
  void set_rho() { command("set group all d_rho 1000"); }
};

TEST_F(PairDeathTest, PairStyleUnknownKeyword)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/sph bogus"},
                      "ERROR: pair_style dmp/sph: unknown keyword 'bogus'; the keywords are "
                      "'noslip plain\\|mirror', 'simd auto\\|baseline\\|avx2\\|avx512', "
                      "'prune FRACTION\\|no' and 'core FRACTION\\|no'");
}

TEST_F(PairDeathTest, PairStyleBadSimdValue)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/sph noslip mirror simd avx3"},
                      "ERROR: pair_style dmp/sph: simd value 'avx3' is not 'auto', 'baseline', "
                      "'avx2' or 'avx512'; use 'simd auto'");
}

TEST_F(PairDeathTest, PairStyleNoslipBadValue)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/sph noslip sideways"},
                      "ERROR: pair_style dmp/sph: noslip value 'sideways' is not 'plain' or "
                      "'mirror'");
}

TEST_F(PairDeathTest, PairStyleNoslipMissingValue)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/sph noslip"},
                      "ERROR: pair_style dmp/sph: keyword 'noslip' needs a value, 'plain' or "
                      "'mirror'");
}

// dmp/fsi shares the noslip parser, with its stricter grammar: nothing or exactly one
// 'noslip plain|mirror', any other argument list named from its first word
TEST_F(PairDeathTest, FsiNoslipBadValueNamesFirstWord)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/fsi noslip sideways"},
                      "ERROR: pair_style dmp/fsi: unexpected arguments starting at 'noslip'; the "
                      "only keyword is 'noslip plain\\|mirror' \\(the coefficients go in");
}

TEST_F(PairDeathTest, FsiNoslipOnlyOnce)
{
  base();
  EXPECT_LAMMPS_ERROR({"pair_style dmp/fsi noslip mirror noslip plain"},
                      "ERROR: pair_style dmp/fsi: unexpected arguments starting at 'noslip'");
}

TEST_F(PairDeathTest, PairCoeffNeedsSixValues)
{
  base();
  command("pair_style dmp/sph");
  EXPECT_LAMMPS_ERROR({"pair_coeff * * 1000 10 1e-3"},
                      "ERROR: pair_coeff for dmp/sph needs 6 values 'I J rho0 c0 mu h', got 5");
}

TEST_F(PairDeathTest, NegativeRestDensity)
{
  base();
  command("pair_style dmp/sph");
  EXPECT_LAMMPS_ERROR({"pair_coeff 1 1 -1000 10 1e-3 2.5e-4"},
                      "ERROR: pair_coeff 1 1 for dmp/sph: rest density rho0 = -1000 must be > 0");
}

TEST_F(PairDeathTest, ZeroSoundSpeed)
{
  base();
  command("pair_style dmp/sph");
  EXPECT_LAMMPS_ERROR({"pair_coeff 1 1 1000 0 1e-3 2.5e-4"},
                      "ERROR: pair_coeff 1 1 for dmp/sph: sound speed c0 = 0 must be > 0");
}

TEST_F(PairDeathTest, NegativeViscosity)
{
  base();
  command("pair_style dmp/sph");
  EXPECT_LAMMPS_ERROR({"pair_coeff 2 2 1000 10 -1 2.5e-4"},
                      "ERROR: pair_coeff 2 2 for dmp/sph: dynamic viscosity mu = -1 must be >= 0");
}

TEST_F(PairDeathTest, NegativeSupportRadius)
{
  base();
  command("pair_style dmp/sph");
  EXPECT_LAMMPS_ERROR(
      {"pair_coeff 1 2 1000 10 1e-3 -1"},
      "ERROR: pair_coeff 1 2 for dmp/sph: kernel support radius h = -1 must be > 0");
}

TEST_F(PairDeathTest, MissingCrossPair)
{
  base();
  set_rho();
  commands({"pair_style dmp/sph", "pair_coeff 1 1 1000 10 1e-3 2.5e-4",
            "pair_coeff 2 2 1000 10 1e-3 2.5e-4"});
  EXPECT_LAMMPS_ERROR({"run 0"},
                      "ERROR: pair_style dmp/sph: no pair_coeff for types 1 2; add "
                      "'pair_coeff 1 2 rho0 c0 mu h'");
}

TEST_F(PairDeathTest, MissingStateProperty)
{
  base(false);
  with_pair();
  EXPECT_LAMMPS_ERROR({"run 0"},
                      "ERROR: pair_style dmp/sph needs the per-atom SPH property "
                      "'rho', which is not defined; .*property/atom");
}

TEST_F(PairDeathTest, FixUnknownKeyword)
{
  base();
  with_pair();
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph bogus"},
                      "ERROR: fix sph dmp/sph: unknown keyword 'bogus'; the keywords are "
                      "'stationary', 'vest init\\|keep', 'density predict\\|halfstep\\|ab2', "
                      "'check N', 'maxdev X', 'dtlimit error\\|warn\\|none', 'force FX FY FZ' "
                      "and 'inner GROUP'");
}

TEST_F(PairDeathTest, FixCheckKeywords)
{
  base();
  with_pair();
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph check -1"},
                      "ERROR: fix sph dmp/sph: check interval -1 must be >= 0");
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph maxdev 0"},
                      "ERROR: fix sph dmp/sph: maxdev 0 must be > 0");
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph dtlimit maybe"},
                      "ERROR: fix sph dmp/sph: dtlimit value 'maybe' is not 'error', 'warn' or "
                      "'none'");
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph check"},
                      "ERROR: fix sph dmp/sph: keyword 'check' needs a step interval");
}

TEST_F(PairDeathTest, FixVestBadValue)
{
  base();
  with_pair();
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph vest maybe"},
                      "ERROR: fix sph dmp/sph: vest value 'maybe' is not 'init' or 'keep'");
}

TEST_F(PairDeathTest, FixVestMissingValue)
{
  base();
  with_pair();
  EXPECT_LAMMPS_ERROR({"fix sph all dmp/sph stationary vest"},
                      "ERROR: fix sph dmp/sph: keyword 'vest' needs a value, 'init' or 'keep'");
}

// without a fix dmp/sph the pair's own check stops the run
TEST_F(PairDeathTest, ZeroDensityInPair)
{
  base();
  with_pair();
  EXPECT_LAMMPS_ERROR({"run 0"},
                      "ERROR on proc 0: pair_style dmp/sph: atom [0-9]+ \\(type "
                      "[12]\\) has density 0; set the initial density");
}

// with one, the fix reports it first, before any force is computed
TEST_F(PairDeathTest, ZeroDensityInFix)
{
  base();
  with_pair();
  commands({"fix sph all dmp/sph", "timestep 1e-6"});
  EXPECT_LAMMPS_ERROR({"run 0"},
                      "ERROR on proc 0: fix sph dmp/sph: atom [0-9]+ has density 0; "
                      "give every SPH particle its density");
}

// the control: the same input with densities set runs through, so the
// death tests above die of their one defect and not of the setup
TEST_F(PairDeathTest, ValidInputRuns)
{
  base();
  with_pair();
  set_rho();
  commands({"fix sph all dmp/sph", "timestep 1e-6", "run 2"});
  EXPECT_EQ(lmp->update->ntimestep, 2);
}

/* ---------------------------------------------------------------------- */

int main(int argc, char **argv)
{
  return DMPTest::run_all_tests(argc, argv);
}
