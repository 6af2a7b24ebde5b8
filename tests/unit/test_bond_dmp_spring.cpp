/* ----------------------------------------------------------------------
   dmpvalve - unit tests of bond_style dmp/spring in an in-process LAMMPS:
   the two-body damped oscillator against its analytic decay rate and
   damped frequency, no dashpot force for a rigid translation and rotation
   (and the dashpot's formula for a stretch rate), the energy the spring's
   and the virial the whole force's, momentum kept, gamma = 0 bond_style
   harmonic bit for bit (newton on and off), and the errors of malformed
   input (death tests, as in test_pair_dmp_sph.cpp).
------------------------------------------------------------------------- */

#include "lammps_fixture.h"

#include "atom.h"
#include "force.h"
#include "library.h"
#include "update.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

using namespace DMPTest;
using LAMMPS_NS::tagint;

namespace {

const double PI = 3.14159265358979323846;

// one bonded pair: masses M, E = K (r - r0)^2 (spring constant k = 2K), units si
const double M = 1.0e-5;
const double K = 1.0e5;
const double R0 = 1.0e-4;
// the pair's critical damping 2 sqrt(k mu) with k = 2K and mu = M/2
const double GAMMA_CRIT = 2.0 * std::sqrt(K * M);

using Vec = std::array<double, 3>;

Vec sub(const Vec &a, const Vec &b)
{
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dot(const Vec &a, const Vec &b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec cross(const Vec &a, const Vec &b)
{
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec &a)
{
  return std::sqrt(dot(a, a));
}

// least-squares slope of y against x
double slope(const std::vector<double> &x, const std::vector<double> &y)
{
  const double n = (double) x.size();
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < x.size(); i++) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// what a damped oscillation shows: its ringing frequency and its amplitude's decay rate
struct Oscillation {
  double omega_d, lambda;
};

class BondSpringTest : public LammpsTest {
 protected:
  // a periodic 3D box holding `n` atoms given by tag order in `pos`, one bond type per
  // bond; bond_style dmp/spring (or `style`) with coefficients given per bond type
  void atoms_box(const std::vector<Vec> &pos, int nbondtypes)
  {
    EXPECT_EQ(lmp->force->bond_map->count("dmp/spring"), 1u) << "dmp/spring not registered";
    commands({"units si", "atom_style bond", "atom_modify map array", "boundary p p p",
              "region box block 0 1e-3 0 1e-3 0 1e-3 units box",
              fmt::format("create_box 1 box bond/types {} extra/bond/per/atom 4 "
                          "extra/special/per/atom 8",
                          nbondtypes),
              fmt::format("mass 1 {}", M)});
    for (const auto &p : pos)
      command(fmt::format("create_atoms 1 single {} {} {} units box", p[0], p[1], p[2]));
  }
  Vec position(tagint tag) const
  {
    const int i = lmp->atom->map(tag);
    return {lmp->atom->x[i][0], lmp->atom->x[i][1], lmp->atom->x[i][2]};
  }
  Vec force_on(tagint tag) const
  {
    const int i = lmp->atom->map(tag);
    return {lmp->atom->f[i][0], lmp->atom->f[i][1], lmp->atom->f[i][2]};
  }
  void set_velocity(tagint tag, const Vec &v)
  {
    const int i = lmp->atom->map(tag);
    for (int d = 0; d < 3; d++) lmp->atom->v[i][d] = v[d];
  }
  // the pair stretched by 1% of r0 and let go; its oscillation measured
  Oscillation run_pair(double gamma, double dt, int steps);
  double global_compute(const char *id)
  {
    return *(double *) lammps_extract_compute(lmp, id, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR);
  }
};

/* ----------------------------------------------------------------------
   The free two-body oscillator: with s = r - r0 along x, mu s'' = -2K s -
   gamma s', mu = M/2, so s decays as exp(-lambda t) with lambda = gamma/M
   and rings at omega_d = sqrt(omega0^2 - lambda^2), omega0 = 2 sqrt(K/M).
   Measured from the run: omega_d from the zero crossings of s, lambda from
   the peaks' logarithm (both least-squares lines over 6 periods).
------------------------------------------------------------------------- */

Oscillation measure(const std::vector<double> &t, const std::vector<double> &s)
{
  std::vector<double> crossings, index, peak_t, peak_log;
  for (size_t n = 1; n < s.size(); n++)
    if ((s[n - 1] < 0.0) != (s[n] < 0.0)) {
      crossings.push_back(t[n - 1] + (t[n] - t[n - 1]) * s[n - 1] / (s[n - 1] - s[n]));
      index.push_back((double) index.size());
    }
  // a peak: |s| largest of three samples, refined by the parabola through them
  for (size_t n = 1; n + 1 < s.size(); n++) {
    const double a = std::fabs(s[n - 1]), b = std::fabs(s[n]), c = std::fabs(s[n + 1]);
    if (b > a && b >= c) {
      const double h = t[n] - t[n - 1], den = a - 2.0 * b + c;
      const double off = 0.5 * (a - c) / den;
      peak_t.push_back(t[n] + off * h);
      peak_log.push_back(std::log(b - 0.25 * (a - c) * off));
    }
  }
  EXPECT_GE(crossings.size(), 10u);
  EXPECT_GE(peak_t.size(), 10u);
  return {PI / slope(index, crossings), -slope(peak_t, peak_log)};
}

Oscillation BondSpringTest::run_pair(double gamma, double dt, int steps)
{
  atoms_box({{4e-4, 5e-4, 5e-4}, {4e-4 + R0 + 1e-6, 5e-4, 5e-4}}, 1);
  commands({"bond_style dmp/spring", fmt::format("bond_coeff 1 {} {} {}", K, R0, gamma),
            "create_bonds single/bond 1 1 2", "comm_modify vel yes", "fix nve all nve",
            fmt::format("timestep {}", dt), fmt::format("variable s equal x[2]-x[1]-{}", R0),
            "variable t equal time", "fix rec all vector 1 v_t v_s", "thermo 0",
            fmt::format("run {}", steps)});
  const int rows = *(int *) lammps_extract_fix(lmp, "rec", LMP_STYLE_GLOBAL, LMP_SIZE_ROWS, 0, 0);
  std::vector<double> t, s;
  for (int n = 0; n < rows; n++)
    for (int c = 0; c < 2; c++) {
      auto *value =
          (double *) lammps_extract_fix(lmp, "rec", LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY, n, c);
      (c == 0 ? t : s).push_back(*value);
      lammps_free(value);
    }
  return measure(t, s);
}

// 5% of critical damping; omega0 dt = 0.002, 6 damped periods
TEST_F(BondSpringTest, TwoBodyDecayRateAndFrequency)
{
  const double gamma = 0.05 * GAMMA_CRIT;
  const double omega0 = 2.0 * std::sqrt(K / M), lambda = gamma / M;
  const double omega_d = std::sqrt(omega0 * omega0 - lambda * lambda);
  const double dt = 0.002 / omega0;
  const int steps = (int) std::ceil(6.0 * 2.0 * PI / omega_d / dt);
  const Oscillation got = run_pair(gamma, dt, steps);
  const double err_lambda = got.lambda / lambda - 1.0, err_omega = got.omega_d / omega_d - 1.0;
  std::printf("[ measured ] decay rate %.8g 1/s (analytic %.8g, rel. error %.2e), damped "
              "frequency %.8g rad/s (analytic %.8g, rel. error %.2e)\n",
              got.lambda, lambda, err_lambda, got.omega_d, omega_d, err_omega);
  // velocity Verlet computes the step's force from the half-kicked velocity, a lag of dt/2:
  // to first order the dashpot then adds lambda dt to the decay rate and lambda dt / 2 to
  // the frequency (relative; 1e-4 and 5e-5 here), which bound the errors
  EXPECT_LT(std::fabs(err_lambda), 1.2 * lambda * dt);
  EXPECT_LT(std::fabs(err_omega), 0.6 * lambda * dt);
}

/* ----------------------------------------------------------------------
   three bonded atoms (a triangle, springs stretched and compressed), moving
   rigidly: v = V + omega x (x - c). The dashpot sees no stretch rate, so the
   forces are those of gamma = 0 to round-off. Then a stretch rate along one
   bond: the force changes by -gamma (dv . e) e, as the style's header says
------------------------------------------------------------------------- */

class RigidMotion : public BondSpringTest {
 protected:
  const std::vector<Vec> pos = {
      {4e-4, 4e-4, 5e-4}, {5.1e-4, 4.2e-4, 5e-4}, {4.5e-4, 4.9e-4, 5.3e-4}};
  const double gamma = 0.7;

  void SetUp() override
  {
    BondSpringTest::SetUp();
    atoms_box(pos, 1);
    commands({"bond_style dmp/spring", fmt::format("bond_coeff 1 {} {} 0", K, R0),
              "create_bonds single/bond 1 1 2", "create_bonds single/bond 1 2 3",
              "create_bonds single/bond 1 3 1", "comm_modify vel yes"});
  }
  // forces at these velocities with the dashpot off and on
  std::pair<std::vector<Vec>, std::vector<Vec>> forces(const std::vector<Vec> &vel)
  {
    std::pair<std::vector<Vec>, std::vector<Vec>> out;
    for (double g : {0.0, gamma}) {
      command(fmt::format("bond_coeff 1 {} {} {}", K, R0, g));
      for (tagint t = 1; t <= 3; t++) set_velocity(t, vel[t - 1]);
      command("run 0 post no");
      auto &f = (g == 0.0) ? out.first : out.second;
      for (tagint t = 1; t <= 3; t++) f.push_back(force_on(t));
    }
    return out;
  }
};

TEST_F(RigidMotion, TranslationAndRotationFeelNoDashpot)
{
  const Vec V = {0.3, -0.2, 0.5}, omega = {2.0e3, -1.0e3, 3.0e3}, c = {4.6e-4, 4.3e-4, 5.1e-4};
  std::vector<Vec> vel;
  for (const auto &x : pos) {
    const Vec w = cross(omega, sub(x, c));
    vel.push_back({V[0] + w[0], V[1] + w[1], V[2] + w[2]});
  }
  const auto f = forces(vel);
  // the dashpot's scale: gamma times the largest speed of one atom relative to another
  const double scale = gamma * norm(omega) * 2e-4;
  double worst = 0.0, spring = 0.0;
  for (int a = 0; a < 3; a++) {
    worst = std::max(worst, norm(sub(f.second[a], f.first[a])));
    spring = std::max(spring, norm(f.first[a]));
  }
  std::printf("[ measured ] rigid motion: largest dashpot force %.3e N against its scale "
              "gamma |omega| r = %.3e N (spring force %.3e N)\n",
              worst, scale, spring);
  EXPECT_GT(spring, 1.0);    // the springs are not at rest: a real test of the sum
  EXPECT_LT(worst, 1e-12 * scale + 1e-15 * spring);
}

TEST_F(RigidMotion, StretchRateGivesTheDashpotForce)
{
  // atoms 1 and 2 separate along their bond at 0.4 m/s; atom 3 at rest
  const Vec e = sub(pos[0], pos[1]);
  const double r = norm(e);
  const Vec u = {e[0] / r, e[1] / r, e[2] / r};
  const std::vector<Vec> vel = {{0.2 * u[0], 0.2 * u[1], 0.2 * u[2]},
                                {-0.2 * u[0], -0.2 * u[1], -0.2 * u[2]},
                                {0.0, 0.0, 0.0}};
  const auto f = forces(vel);
  // on atom 1 from bond 1-2: -gamma ((v1 - v2) . e) e = -gamma 0.4 e; bond 3-1 sees v3 - v1
  // = -0.2 u, whose component along e31 is its own
  const Vec e31 = sub(pos[2], pos[0]);
  const double r31 = norm(e31);
  const double rate31 = dot(sub(vel[2], vel[0]), e31) / r31;
  for (int d = 0; d < 3; d++) {
    const double expected = -gamma * 0.4 * u[d] + gamma * rate31 * e31[d] / r31;
    EXPECT_NEAR(f.second[0][d] - f.first[0][d], expected, 1e-12 * gamma * 0.4) << "d " << d;
  }
}

/* ----------------------------------------------------------------------
   energy and virial: the tallied bond energy is the spring's K (r - r0)^2
   alone; the bond virial is del . F of the whole force (spring + dashpot),
   i.e. the pressure r F_r / (3 V)
------------------------------------------------------------------------- */

TEST_F(BondSpringTest, EnergyIsTheSpringsVirialTheWholeForce)
{
  const double r = R0 + 3e-6, gamma = 0.4, rate = 0.25;
  atoms_box({{4e-4, 5e-4, 5e-4}, {4e-4 + r, 5e-4, 5e-4}}, 1);
  commands({"bond_style dmp/spring", fmt::format("bond_coeff 1 {} {} {}", K, R0, gamma),
            "create_bonds single/bond 1 1 2", "comm_modify vel yes", "compute eb all pe bond",
            "compute pb all pressure NULL bond", "thermo_style custom step c_eb c_pb"});
  set_velocity(1, {-0.5 * rate, 0.0, 0.0});
  set_velocity(2, {0.5 * rate, 0.0, 0.0});
  command("run 0 post no");
  const double spring_energy = K * (r - R0) * (r - R0);
  // force on atom 2 along +x: -2K (r - r0) - gamma rate; virial r F
  const double f_along = -2.0 * K * (r - R0) - gamma * rate;
  const double volume = 1e-9;
  EXPECT_NEAR(global_compute("eb"), spring_energy, 1e-12 * spring_energy);
  EXPECT_NEAR(global_compute("pb"), r * f_along / (3.0 * volume),
              1e-12 * std::fabs(r * f_along / (3.0 * volume)));
  EXPECT_NEAR(force_on(2)[0], f_along, 1e-12 * std::fabs(f_along));
}

/* ----------------------------------------------------------------------
   a simple-cubic block of 4^3 atoms, periodic (bonds across the boundary:
   ghosts' velocities), springs displaced and moving at random
------------------------------------------------------------------------- */

void lattice_block(LammpsInstance &inst, const std::string &style, const std::string &coeff,
                   const char *newton)
{
  inst.commands(
      {"units si", "atom_style bond", "atom_modify map array", "boundary p p p",
       fmt::format("newton on {}", newton), "lattice sc 1e-4", "region box block 0 4 0 4 0 4",
       "create_box 1 box bond/types 1 extra/bond/per/atom 6 extra/special/per/atom 30",
       "create_atoms 1 box", fmt::format("mass 1 {}", M), "neighbor 2e-5 bin", style, coeff,
       "special_bonds lj 0.0 1.0 1.0", "pair_style zero 1.5e-4", "pair_coeff * *",
       // create_bonds many initialises LAMMPS: the dashpot's check runs there
       "comm_modify vel yes", "create_bonds many all all 1 0.99e-4 1.01e-4",
       "displace_atoms all random 2e-6 2e-6 2e-6 4711 units box",
       "velocity all create 7e17 5813 loop geom", "fix nve all nve", "timestep 1e-7", "thermo 0"});
}

std::array<double, 3> momentum(LAMMPS_NS::LAMMPS *lmp, double *sum_abs)
{
  std::array<double, 3> p = {0.0, 0.0, 0.0};
  *sum_abs = 0.0;
  const auto *atom = lmp->atom;
  for (int i = 0; i < atom->nlocal; i++) {
    for (int d = 0; d < 3; d++) p[d] += M * atom->v[i][d];
    *sum_abs += M *
        std::sqrt(atom->v[i][0] * atom->v[i][0] + atom->v[i][1] * atom->v[i][1] +
                  atom->v[i][2] * atom->v[i][2]);
  }
  return p;
}

TEST_F(BondSpringTest, MomentumKept)
{
  lattice_block(*inst, "bond_style dmp/spring", fmt::format("bond_coeff 1 {} {} 0.5", K, R0), "on");
  command("run 0 post no");
  double abs0 = 0.0, abs1 = 0.0;
  const auto p0 = momentum(lmp, &abs0);
  command("run 2000 post no");
  const auto p1 = momentum(lmp, &abs1);
  const double drift = std::sqrt(std::pow(p1[0] - p0[0], 2) + std::pow(p1[1] - p0[1], 2) +
                                 std::pow(p1[2] - p0[2], 2)) /
      abs0;
  std::printf("[ measured ] momentum drift over 2000 steps: %.3e of sum |m v|; sum |m v| "
              "fell to %.3f of its start (the dashpots at work)\n",
              drift, abs1 / abs0);
  EXPECT_LT(drift, 1e-13);
  EXPECT_LT(abs1, 0.9 * abs0);
}

class HarmonicIdentity : public ::testing::TestWithParam<const char *> {};

TEST_P(HarmonicIdentity, GammaZeroIsBondStyleHarmonicBitForBit)
{
  const char *newton = GetParam();
  LammpsInstance harmonic, spring;
  lattice_block(harmonic, "bond_style harmonic", fmt::format("bond_coeff 1 {} {}", K, R0), newton);
  lattice_block(spring, "bond_style dmp/spring", fmt::format("bond_coeff 1 {} {} 0", K, R0),
                newton);
  for (auto *inst : {&harmonic, &spring})
    inst->commands({"compute eb all pe bond", "thermo_style custom step c_eb", "run 300"});
  auto *a = harmonic.lmp->atom, *b = spring.lmp->atom;
  ASSERT_EQ(a->nlocal, b->nlocal);
  int differ = 0;
  for (int i = 0; i < a->nlocal; i++) {
    const int j = b->map(a->tag[i]);
    for (int d = 0; d < 3; d++)
      differ +=
          (a->x[i][d] != b->x[j][d]) + (a->v[i][d] != b->v[j][d]) + (a->f[i][d] != b->f[j][d]);
  }
  EXPECT_EQ(differ, 0) << "values differing from bond_style harmonic after 300 steps";
  const double ea =
      *(double *) lammps_extract_compute(harmonic.lmp, "eb", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR);
  const double eb =
      *(double *) lammps_extract_compute(spring.lmp, "eb", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR);
  EXPECT_EQ(ea, eb);
  EXPECT_GT(ea, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Newton, HarmonicIdentity, ::testing::Values("on", "off"));

/* ----------------------------------------------------------------------
   malformed input: each a clear error naming the command, value and fix
------------------------------------------------------------------------- */

class BondSpringDeathTest : public BondSpringTest {
 protected:
  void base()
  {
    atoms_box({{4e-4, 5e-4, 5e-4}, {5e-4, 5e-4, 5e-4}}, 2);
    command("bond_style dmp/spring");
  }
};

TEST_F(BondSpringDeathTest, NegativeCoefficients)
{
  base();
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 -1e5 1e-4 0.1"},
                      "ERROR: bond_coeff 1 for dmp/spring: spring constant K = -1e5 must be >= "
                      "0 \\(E = K \\(r - r0\\)\\^2");
  EXPECT_LAMMPS_ERROR({"bond_coeff 2 1e5 -1e-4 0.1"},
                      "ERROR: bond_coeff 2 for dmp/spring: rest length r0 = -1e-4 must be >= 0");
  EXPECT_LAMMPS_ERROR({"bond_coeff * 1e5 1e-4 -0.1"},
                      "ERROR: bond_coeff \\* for dmp/spring: dashpot gamma = -0.1 must be >= 0 "
                      "\\(force per relative velocity along the bond");
}

TEST_F(BondSpringDeathTest, WrongCountAndNotANumber)
{
  base();
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 1e5 1e-4"},
                      "ERROR: bond_coeff for dmp/spring needs 4 values 'T K r0 gamma', got 3");
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 1e5 1e-4 0.1 2"},
                      "ERROR: bond_coeff for dmp/spring needs 4 values 'T K r0 gamma', got 5");
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 1e5 1e-4 soft"},
                      "ERROR: bond_coeff 1 for dmp/spring: dashpot gamma = 'soft' is not a "
                      "number; the coefficients are 'T K r0 gamma'");
  // ours in LAMMPS 2021 (its atof gives inf), utils::numeric's own in LAMMPS 2025
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 1e5 1e400 0.1"},
                      "ERROR: (bond_coeff 1 for dmp/spring: rest length r0 =|Floating point "
                      "number) 1e400 (is|in input script or data file is) out of range");
  EXPECT_LAMMPS_ERROR({"bond_coeff 1 nan 1e-4 0.1"},
                      "ERROR: bond_coeff 1 for dmp/spring: spring constant K = 'nan' is not a "
                      "number");
}

TEST_F(BondSpringDeathTest, StyleTakesNoArguments)
{
  atoms_box({{4e-4, 5e-4, 5e-4}}, 1);
  EXPECT_LAMMPS_ERROR({"bond_style dmp/spring 0.1"},
                      "ERROR: bond_style dmp/spring takes no arguments, got '0.1'; its "
                      "coefficients go in 'bond_coeff T K r0 gamma'");
}

// a dashpot without ghost velocities stops the run; gamma = 0 everywhere needs none
TEST_F(BondSpringDeathTest, DashpotNeedsGhostVelocities)
{
  base();
  commands(
      {"bond_coeff 1 1e5 1e-4 0", "bond_coeff 2 1e5 1e-4 0.25", "create_bonds single/bond 1 1 2"});
  EXPECT_LAMMPS_ERROR({"run 0"},
                      "ERROR: bond_style dmp/spring: bond type 2 has a dashpot \\(gamma = 0.25\\), "
                      "which reads the velocities of ghost atoms, and they are not communicated; "
                      "add 'comm_modify vel yes' to the input before this command");
}

// the controls: the same inputs run through once the one defect is gone
TEST_F(BondSpringDeathTest, ValidInputRuns)
{
  base();
  commands({"bond_coeff 1 1e5 1e-4 0", "bond_coeff 2 1e5 1e-4 0", "create_bonds single/bond 1 1 2",
            "fix nve all nve", "timestep 1e-8", "run 2"});
  commands({"bond_coeff 2 0 0 0.25", "comm_modify vel yes", "run 2"});
  EXPECT_EQ(lmp->update->ntimestep, 4);
}

}    // namespace

/* ---------------------------------------------------------------------- */

int main(int argc, char **argv)
{
  return DMPTest::run_all_tests(argc, argv);
}
