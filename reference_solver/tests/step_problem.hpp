// One step's contact problem as the stepper leaves it after gauss_seidel(): a scene is
// advanced, then one more step runs with the sweeps capped, and the table, the bodies
// and the free velocities (v_free = v - M^-1 H^T r, rebuilt from the impulses) are kept,
// with the options the stepper gives Gauss-Seidel. The positions have moved by that last
// step; the problem's data (normals, shifts, q) are those of the step.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "newton.hpp"
#include "stepper.hpp"

namespace dem2d_test {

struct StepProblem {
  dem2d::World world;
  std::unique_ptr<dem2d::Stepper> stepper;
  dem2d::BodyMetric metric;
  dem2d::StepInfo info;
  double rho = 1;

  std::vector<dem2d::Contact>& contacts() { return stepper->contacts().c; }
  dem2d::Body* bodies() { return world.body.data(); }
  std::size_t nbodies() const { return world.body.size(); }
  // As Stepper::step fills SolveOptions, then through newton_options() as it would wire
  // the second stage.
  dem2d::NewtonOptions options(double tolerance) {
    const auto& t = stepper->contacts();
    dem2d::SolveOptions o;
    o.tolerance = tolerance;
    o.local_iterations = stepper->params().local_iterations;
    o.rho = rho;
    o.qnorm = info.qnorm;
    o.qn = t.qn.data();
    o.qt = t.qt.data();
    o.wn = t.wn.data();
    o.wt = t.wt.data();
    return dem2d::newton_options(o);
  }
  // Zero impulses, bodies at the free velocities: Newton from a cold start.
  void cold() {
    dem2d::apply_impulses(contacts(), bodies(), nbodies(), metric,
                          std::vector<double>(2 * contacts().size(), 0.0));
  }
};

// `before` ordinary steps, then one with at most `sweeps` Gauss-Seidel sweeps.
inline std::unique_ptr<StepProblem> capture_step(const dem2d::Scene& sc, int before, int sweeps) {
  auto p = std::make_unique<StepProblem>();
  const dem2d::Parameters par = dem2d::parameters_from_scene(sc);
  p->world = dem2d::world_from_scene(sc);
  p->stepper = std::make_unique<dem2d::Stepper>(p->world, par.step);
  const double dt = par.step.dt;
  for (int k = 0; k < before; ++k) p->stepper->step(k * dt);
  dem2d::StepParams sp = par.step;
  sp.max_iterations = sweeps;
  sp.jam_window = 0;
  sp.newton_iterations = 0;  // the state Gauss-Seidel leaves, for the tests to finish
  p->stepper->set_params(sp);
  p->info = p->stepper->step(before * dt);
  const auto& t = p->stepper->contacts();
  double wsum = 0;
  for (double w : t.wn) wsum += w;
  p->rho = t.wn.empty() ? 1.0 : static_cast<double>(t.wn.size()) / wsum;
  const std::size_t nb = p->world.body.size();
  p->metric.free = p->world.body;
  for (const dem2d::Contact& c : t.c) dem2d::push_impulse(c, p->metric.free.data(), -c.rn, -c.rt);
  p->metric.mx.resize(nb);
  p->metric.my.resize(nb);
  p->metric.mI.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const dem2d::Body& b = p->world.body[k];
    p->metric.mx[k] = b.imx > 0 ? 1.0 / b.imx : 0.0;
    p->metric.my[k] = b.imy > 0 ? 1.0 / b.imy : 0.0;
    p->metric.mI[k] = b.iI > 0 ? 1.0 / b.iI : 0.0;
  }
  return p;
}

inline std::unique_ptr<StepProblem> capture_step(const std::string& scene_text,
                                                 const std::vector<std::string>& sets,
                                                 int before, int sweeps) {
  return capture_step(scene_from_text(scene_text, sets), before, sweeps);
}

}  // namespace dem2d_test
