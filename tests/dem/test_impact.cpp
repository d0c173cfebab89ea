// Head-on and oblique impacts against closed forms and against a CVODE integration of the same
// single-contact ODE.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "dem/integrate/time_step.hpp"
#include "tests/dem/helpers.hpp"

using namespace calbench::dem;

namespace {

constexpr double radius = 2.5e-3;

// SUNDIALS 6 needs a context for every object; one RAII owner per integration.
struct SundialsContext {
  SUNContext context = nullptr;
  SundialsContext() {
    if (SUNContext_Create(nullptr, &context) != 0) throw std::runtime_error("SUNContext_Create failed");
  }
  ~SundialsContext() { SUNContext_Free(&context); }
  SundialsContext(const SundialsContext&) = delete;
  SundialsContext& operator=(const SundialsContext&) = delete;
};

struct ContactOde {
  double stiffness;        // 4/3 E* sqrt(r*)
  double youngs;           // E*
  double effective_radius; // r*
  double damping_factor;   // -2 sqrt(5/6) beta sqrt(m*)
  double effective_mass;   // m*
};

// y = (delta, d delta/dt):  m* delta'' = -(4/3 E* sqrt(r*) delta^1.5 + c sqrt(2 E* sqrt(r* delta)) delta').
int rhs(sunrealtype, N_Vector y, N_Vector dy, void* data) {
  const auto& p = *static_cast<const ContactOde*>(data);
  const double delta = std::max(NV_Ith_S(y, 0), 0.0), rate = NV_Ith_S(y, 1);
  const double normal_stiffness = 2.0 * p.youngs * std::sqrt(p.effective_radius * delta);
  const double force = p.stiffness * std::pow(delta, 1.5) + p.damping_factor * std::sqrt(normal_stiffness) * rate;
  NV_Ith_S(dy, 0) = rate;
  NV_Ith_S(dy, 1) = -force / p.effective_mass;
  return 0;
}

int overlap_root(sunrealtype, N_Vector y, sunrealtype* g, void*) {
  g[0] = NV_Ith_S(y, 0);
  return 0;
}

/// Restitution of the single-contact ODE, integrated by CVODE (Adams, rtol 1e-12) to the root
/// where the overlap returns to zero.
double cvode_restitution(ContactOde ode, double impact_speed, double contact_time_guess) {
  SundialsContext sun;
  N_Vector y = N_VNew_Serial(2, sun.context);
  NV_Ith_S(y, 0) = 0.0;
  NV_Ith_S(y, 1) = impact_speed;
  void* cvode = CVodeCreate(CV_ADAMS, sun.context);
  SUNMatrix jacobian = SUNDenseMatrix(2, 2, sun.context);
  SUNLinearSolver solver = SUNLinSol_Dense(y, jacobian, sun.context);
  REQUIRE(CVodeInit(cvode, rhs, 0.0, y) == CV_SUCCESS);
  REQUIRE(CVodeSStolerances(cvode, 1e-12, 1e-18) == CV_SUCCESS);
  REQUIRE(CVodeSetUserData(cvode, &ode) == CV_SUCCESS);
  REQUIRE(CVodeSetLinearSolver(cvode, solver, jacobian) == CV_SUCCESS);
  REQUIRE(CVodeSetMaxNumSteps(cvode, 1000000) == CV_SUCCESS);
  REQUIRE(CVodeRootInit(cvode, 1, overlap_root) == CV_SUCCESS);
  int direction = -1;
  REQUIRE(CVodeSetRootDirection(cvode, &direction) == CV_SUCCESS);
  double t = 0.0;
  const int flag = CVode(cvode, 10.0 * contact_time_guess, y, &t, CV_NORMAL);
  REQUIRE(flag == CV_ROOT_RETURN);
  const double rebound = -NV_Ith_S(y, 1) / impact_speed;
  SUNLinSolFree(solver);
  SUNMatDestroy(jacobian);
  CVodeFree(&cvode);
  N_VDestroy(y);
  return rebound;
}

struct Impact {
  double contact_time;   // [s] steps with positive overlap times dt
  double peak_force;     // [N] on the wall
  double restitution;    // rebound / impact speed
};

/// A sphere falling (without gravity) at `speed` onto a floor; returns what the run measured.
Impact wall_impact(const contact::ContactLaw& l, double restitution, double speed, double steps_per_contact) {
  material::PairParameters pair;
  pair.restitution = restitution;
  Simulation sim(test::table(pair), l);
  sim.set_gravity(Vec3::Zero());
  sim.add_wall(test::floor_plane());
  sim.add_sphere(Vec3(0, 0, radius * 1.001), radius, 0, Vec3(0, 0, -speed));
  const auto& p = sim.pair_table().pair(0, 1);
  const double t_c = integrate::hertz_contact_time(sim.spheres().mass[0], radius, p.effective_youngs_modulus, speed);
  sim.set_time_step(t_c / steps_per_contact);
  Impact result{0.0, 0.0, 0.0};
  bool touched = false;
  for (int s = 0; s < 100 * steps_per_contact; ++s) {
    sim.step();
    const bool touching = sim.wall_contact_count() > 0;
    if (touching) {
      touched = true;
      result.contact_time += sim.time_step();
      result.peak_force = std::max(result.peak_force, -sim.wall_force(0).z());
    } else if (touched) {
      break;
    }
  }
  result.restitution = sim.spheres().velocity[0].z() / speed;
  return result;
}

ContactOde wall_ode(const material::MixedPair& p, double mass) {
  return {4.0 / 3.0 * p.effective_youngs_modulus * std::sqrt(radius), p.effective_youngs_modulus, radius,
          -2.0 * std::sqrt(5.0 / 6.0) * p.damping_ratio * std::sqrt(mass), mass};
}

}  // namespace

TEST_CASE("An elastic sphere-wall impact lasts the Hertz contact time and peaks at the Hertz force", "[physics]") {
  const auto l = test::law("hertz", "none", "none", "none");
  for (double speed : {0.1, 1.0, 5.0}) {
    const Impact impact = wall_impact(l, 0.5, speed, 2000);
    material::PairParameters pair;
    const auto t = test::table(pair);
    auto table = t;
    table.finalise();
    const auto& p = table.pair(0, 1);
    const double mass = 326.0 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
    INFO("impact speed " << speed << " m/s");
    CHECK(impact.contact_time ==
          Approx(integrate::hertz_contact_time(mass, radius, p.effective_youngs_modulus, speed)).epsilon(0.01));
    CHECK(impact.peak_force ==
          Approx(integrate::hertz_peak_force(mass, radius, p.effective_youngs_modulus, speed)).epsilon(0.01));
    CHECK(impact.restitution == Approx(1.0).epsilon(1e-3));
  }
}

TEST_CASE("An elastic head-on sphere-sphere impact lasts the Hertz contact time", "[physics]") {
  material::PairParameters pair;
  Simulation sim(test::table(pair), test::law("hertz", "none", "none", "none"));
  sim.set_gravity(Vec3::Zero());
  const double speed = 1.0;  // each sphere, so the approach speed is 2 m/s
  sim.add_sphere(Vec3(-radius * 1.001, 0, 0), radius, 0, Vec3(speed, 0, 0));
  sim.add_sphere(Vec3(radius * 1.001, 0, 0), radius, 0, Vec3(-speed, 0, 0));
  const double mass = sim.spheres().mass[0];
  const auto& p = sim.pair_table().pair(0, 0);
  const double t_c = integrate::hertz_contact_time(mass / 2, radius / 2, p.effective_youngs_modulus, 2 * speed);
  const double f_max = integrate::hertz_peak_force(mass / 2, radius / 2, p.effective_youngs_modulus, 2 * speed);
  sim.set_time_step(t_c / 2000);
  double duration = 0.0, peak = 0.0;
  bool touched = false;
  for (int s = 0; s < 10000; ++s) {
    sim.step();
    if (sim.pair_contact_count() > 0) {
      touched = true;
      duration += sim.time_step();
      peak = std::max(peak, -sim.spheres().force[0].x());
    } else if (touched) {
      break;
    }
  }
  CHECK(duration == Approx(t_c).epsilon(0.01));
  CHECK(peak == Approx(f_max).epsilon(0.01));
  CHECK(sim.spheres().velocity[0].x() == Approx(-speed).epsilon(1e-3));
  CHECK(sim.spheres().velocity[1].x() == Approx(speed).epsilon(1e-3));
}

TEST_CASE("The restitution the damping produces agrees with a CVODE integration of the same contact ODE",
          "[physics]") {
  const auto l = test::law("hertz", "hertz_mindlin", "none", "none");
  const double speed = 1.0;
  const double mass = 326.0 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  std::printf("\nrestitution: input e | CVODE (same ODE) | explicit, 1000 steps/contact | explicit, 20%% Rayleigh"
              " | 5%% Rayleigh\n");
  double worst_coarse = 0.0, worst_finer = 0.0;
  for (int k = 1; k <= 19; ++k) {
    const double e = 0.05 * k;
    const Impact fine = wall_impact(l, e, speed, 1000);
    material::PairParameters pair;
    pair.restitution = e;
    auto table = test::table(pair);
    table.finalise();
    const auto& p = table.pair(0, 1);
    const double t_c = integrate::hertz_contact_time(mass, radius, p.effective_youngs_modulus, speed);
    const double reference = cvode_restitution(wall_ode(p, mass), speed, t_c);
    // The same impact at the production step (20% of Rayleigh, about 12 steps a contact) and at a
    // quarter of it.
    const auto& stalk = table.material(0);
    const double rayleigh = integrate::rayleigh_time(radius, stalk.density, stalk.shear_modulus(), stalk.poisson_ratio);
    const Impact coarse = wall_impact(l, e, speed, t_c / (0.2 * rayleigh));
    const Impact finer = wall_impact(l, e, speed, t_c / (0.05 * rayleigh));
    std::printf("  %.2f | %.5f | %.5f | %.5f | %.5f\n", e, reference, fine.restitution, coarse.restitution,
                finer.restitution);
    INFO("input e = " << e);
    CHECK(fine.restitution == Approx(reference).epsilon(0.005));
    worst_coarse = std::max(worst_coarse, std::abs(coarse.restitution - reference));
    worst_finer = std::max(worst_finer, std::abs(finer.restitution - reference));
  }
  // At the production step the explicit integration misses e by up to 0.016 (e = 0.05 comes back as
  // 0.035, 0.60 as 0.612: where the contact starts within a step decides the sign); a quarter of the
  // step shrinks the worst miss at least twofold, so it is the step's error, not the damping's.
  INFO("worst |e - CVODE| at 20% Rayleigh " << worst_coarse << ", at 5% " << worst_finer);
  CHECK(worst_coarse < 0.02);
  CHECK(worst_finer < 0.5 * worst_coarse);
}

TEST_CASE("The EDEM damping formula returns the input restitution of a Hertz contact (a finding)", "[physics]") {
  // beta of eq. (4) is the linear-spring value and was expected to miss e for Hertz stiffness.
  // Integrated exactly (CVODE, rtol 1e-12), the factor 2 sqrt(5/6) with S_n = 2 E* sqrt(r* delta)
  // gives back e to 1e-9 over 0.05-0.95 (the table above); an independent RK4 agrees to 1e-7.
  // What misses e is the explicit integration at coarse steps (the last column of the table).
  const double mass = 326.0 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  material::PairParameters pair;
  pair.restitution = 0.45;
  auto table = test::table(pair);
  table.finalise();
  const auto& p = table.pair(0, 1);
  const double t_c = integrate::hertz_contact_time(mass, radius, p.effective_youngs_modulus, 1.0);
  const double produced = cvode_restitution(wall_ode(p, mass), 1.0, t_c);
  // Independent of speed: the Hertz–Mindlin damping is scale-free in v (Tsuji et al. 1992).
  CHECK(cvode_restitution(wall_ode(p, mass), 0.1, t_c) == Approx(produced).epsilon(1e-6));
  CHECK(produced == Approx(0.45).epsilon(1e-6));
}

namespace {

struct Rebound {
  Vec3 velocity, angular_velocity;
  double normal_impulse;  // [N s] of the positive (repulsive) normal force
  double tangential_impulse;
};

// A stiff sphere (E = 1e9 Pa, so the lever arm R - delta is R within 0.5%) hitting the floor.
Rebound oblique_impact(double restitution, double mu, double v_n, double v_t) {
  material::PairParameters pair;
  pair.restitution = restitution;
  pair.sliding_friction = mu;
  const bool elastic = restitution == 1.0;
  Simulation sim(test::table(pair, test::stalk(1e9)),
                 test::law("hertz", elastic ? "none" : "hertz_mindlin", "mindlin", "none"));
  sim.set_gravity(Vec3::Zero());
  sim.add_wall(test::floor_plane());
  sim.add_sphere(Vec3(0, 0, radius * 1.0001), radius, 0, Vec3(v_t, 0, -v_n));
  sim.set_time_step(sim.rayleigh_time() * 0.02);
  Rebound r{Vec3::Zero(), Vec3::Zero(), 0.0, 0.0};
  bool touched = false;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    if (sim.wall_contact_count() > 0) {
      touched = true;
      r.normal_impulse += std::max(-sim.wall_force(0).z(), 0.0) * sim.time_step();
      r.tangential_impulse += sim.wall_force(0).x() * sim.time_step();
    } else if (touched) {
      break;
    }
  }
  REQUIRE(touched);
  REQUIRE(sim.wall_contact_count() == 0);
  r.velocity = sim.spheres().velocity[0];
  r.angular_velocity = sim.spheres().angular_velocity[0];
  return r;
}

}  // namespace

TEST_CASE("An elastic oblique impact beyond the friction limit slides: v_t' = v_t - 2 mu v_n, omega R = 5 mu v_n",
          "[physics]") {
  // Rigid-body Coulomb limit with e = 1 (Maw, Barber, Fawcett 1976): gross sliding throughout
  // when v_t / v_n > 7/2 mu (1 + e) = 7 mu.
  const double mu = 0.3, v_n = 1.0;
  for (double ratio : {1.2, 2.0, 4.0}) {
    const double v_t = ratio * 7.0 * mu * v_n;
    const Rebound r = oblique_impact(1.0, mu, v_n, v_t);
    INFO("v_t/v_n = " << v_t / v_n);
    CHECK(r.velocity.z() == Approx(v_n).epsilon(1e-3));
    CHECK(r.velocity.x() == Approx(v_t - 2.0 * mu * v_n).epsilon(0.01));
    CHECK(r.angular_velocity.y() * radius == Approx(5.0 * mu * v_n).epsilon(0.01));
  }
}

TEST_CASE("A damped oblique impact in the sliding regime transmits mu times the normal impulse", "[physics]") {
  const double mu = 0.3, e = 0.5, v_n = 1.0;
  const double v_t = 2.0 * 3.5 * mu * (1 + e) * v_n;
  const Rebound r = oblique_impact(e, mu, v_n, v_t);
  const double mass = 326.0 * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  CHECK(r.tangential_impulse == Approx(mu * r.normal_impulse).epsilon(1e-3));
  CHECK(r.velocity.x() == Approx(v_t - mu * r.normal_impulse / mass).epsilon(1e-3));
  CHECK(r.angular_velocity.y() * radius == Approx(2.5 * mu * r.normal_impulse / mass).epsilon(0.01));
}

TEST_CASE("An elastic oblique impact below the friction limit sticks: less than mu times the normal impulse",
          "[physics]") {
  const double mu = 0.3, v_n = 1.0;
  for (double ratio : {0.1, 0.5}) {
    const double v_t = ratio * 7.0 * mu * v_n;
    const Rebound r = oblique_impact(1.0, mu, v_n, v_t);
    const double tangential = v_t - r.velocity.x();
    INFO("v_t/v_n = " << v_t / v_n);
    // Angular impulse about the centre is R times the tangential impulse: omega R = 5/2 dv_t.
    CHECK(r.angular_velocity.y() * radius == Approx(2.5 * tangential).epsilon(0.01));
    CHECK(tangential < 0.9 * 2.0 * mu * v_n);
    // Sticking, the contact point's slip u = v_t - omega R oscillates on the tangential spring:
    // the impulse lies between 0 and the full reversal u' = -u, i.e. 4/7 v_t (Maw et al. 1976;
    // the rigid no-slip value 2/7 v_t is the middle of that range, not a bound).
    CHECK(tangential > 0.0);
    CHECK(tangential < 4.0 / 7.0 * v_t);
  }
}
