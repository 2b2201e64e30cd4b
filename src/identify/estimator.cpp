#include "hydrosteer/identify/estimator.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <functional>
#include <optional>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "excitation_spectrum.hpp"
#include "segment_model.hpp"

namespace hydrosteer::identify {

namespace {

using detail::ContinuousParameter;
using detail::FitContext;
using detail::FreeParameters;
using detail::SegmentModel;

/// 95 % two-sided normal quantile (its square, 3.84, is the chi-square 95 % point with one degree
/// of freedom: the rise the profile check expects at an interval's ends).
constexpr double kZ95 = 1.959963984540054;

/// The segments' first plant instants: consecutive segments of L instants from instant 0,
/// spread evenly over the log when there are more than `max_segments`.
std::vector<std::size_t> segment_starts(std::size_t rows, std::size_t length,
                                        std::size_t max_segments) {
  std::vector<std::size_t> starts;
  const std::size_t available = rows / length;
  const std::size_t count = std::min(available, max_segments);
  for (std::size_t i = 0; i < count; ++i) {
    // Evenly over the available ones (all of them when count == available).
    const std::size_t slot = count == available ? i : i * available / count;
    starts.push_back(slot * length);
  }
  return starts;
}

/// Ends a fit once it is converged in the statistical sense: two successive successful steps
/// each lowered the cost by less than kCostChange, and the Gauss-Newton model predicted less
/// than that for the step taken (cost_change / relative_decrease). The cost is half the
/// chi-square of the normalised residuals, so the estimate is then within about a tenth of its
/// standard error of the optimum (a chi-square change of 0.01); Ceres' relative tolerances
/// would walk on for dozens of iterations along a flat valley to no statistical purpose.
class StatisticallyConverged : public ceres::IterationCallback {
 public:
  static constexpr double kCostChange = 5.0e-3;
  /// `on_new_bound` tells whether a free coordinate of theta sits on a bound (the state is
  /// updated every iteration): the fit then stops, for the caller to hold it there.
  explicit StatisticallyConverged(std::function<bool()> on_new_bound)
      : on_new_bound_(std::move(on_new_bound)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (!s.step_is_successful || s.iteration == 0) return ceres::SOLVER_CONTINUE;
    bounded_ = on_new_bound_() ? bounded_ + 1 : 0;
    if (bounded_ >= 2) {
      stopped_on_bound_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    const double predicted = s.relative_decrease > 0.0 ? s.cost_change / s.relative_decrease
                                                       : s.cost_change;
    quiet_ = s.cost_change < kCostChange && predicted < kCostChange ? quiet_ + 1 : 0;
    return quiet_ >= 2 ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<bool()> on_new_bound_;
  int quiet_ = 0;
  int bounded_ = 0;
  bool stopped_on_bound_ = false;

 public:
  /// True when the fit was stopped because a coordinate reached a bound (not converged).
  [[nodiscard]] bool stopped_on_bound() const noexcept { return stopped_on_bound_; }
};

/// One least-squares problem: the parameter vector, the segment states, the Ceres problem over
/// them.
class SegmentFit {
 public:
  SegmentFit(const sim::Scenario& rig, const ExperimentLog& log, const FreeParameters& free,
             const std::vector<std::size_t>& starts, std::size_t segment_samples, int substeps,
             std::span<const double> theta_start)
      : free_(free), theta_(theta_start.begin(), theta_start.end()) {
    context_.log = &log;
    context_.free = &free;
    context_.base = rig;
    // The segments integrate the plant only; its reference and disturbance play no part.
    context_.base.reference = sim::SineReference{0.0, 0.0, 0.0, 0.0};
    context_.base.disturbance = sim::DisturbanceSpec{};
    context_.base.open_loop = false;
    context_.base.controller = control::ProportionalGains{};
    context_.base.design_plant.reset();
    context_.base.simulation.duration_s =
        static_cast<double>(segment_samples) * log.sample_period_s;
    context_.base.simulation.control_period_s = log.sample_period_s;
    // Fixed sub-steps: the adaptive rule would change the step count between the perturbed
    // evaluations of a finite difference and between iterations (a jump of the cost, not a
    // slope). The caller picks the count for the log's stiffest state and the spool of the
    // fit's start, and refits when the estimate needs more.
    context_.base.simulation.adaptive_substeps = false;
    context_.base.simulation.plant_substeps = substeps;
    context_.assembly = std::make_shared<const sim::Assembly>(context_.base);
    context_.segment_samples = segment_samples;
    context_.skipped_rows = static_cast<std::size_t>(std::ceil(free.max_latency_periods));
    const OutputNoise noise = output_noise(rig.sensors);
    context_.weights.position = 1.0 / noise.position_m;
    context_.weights.pressure1 = 1.0 / noise.pressure1_Pa;
    context_.weights.pressure2 = 1.0 / noise.pressure2_Pa;
    context_.weights.pressures = log.has_pressures();
    const auto& plant = rig.plant;
    context_.scaling.size = 4;
    const double mid = 0.5 * (plant.fluid.supply_pressure_Pa + plant.fluid.return_pressure_Pa);
    context_.scaling.centre = model::PlantState();
    context_.scaling.centre.pressure1() = mid;
    context_.scaling.centre.pressure2() = mid;
    context_.scaling.scale << 1.0e-3, 1.0e-2, 1.0e6, 1.0e6, 1.0, 1.0;
    sim::Scenario at_start = rig;
    free.apply(theta_, at_start);
    context_.spool_warmup = detail::spool_warmup_periods(at_start.plant.valve, log.sample_period_s);

    states_.resize(starts.size() * context_.scaling.size);
    const auto latency =
        static_cast<std::size_t>(std::llround(free.latency_periods(theta_)));
    for (std::size_t s = 0; s < starts.size(); ++s) {
      models_.emplace_back(&context_, starts[s]);
      const model::PlantState x0 = detail::initial_state(context_, starts[s] + latency, starts[s]);
      context_.scaling.normalise(x0, std::span<double>(&states_[s * context_.scaling.size],
                                                       context_.scaling.size));
    }
    build_problem();
  }

  SegmentFit(const SegmentFit&) = delete;
  SegmentFit& operator=(const SegmentFit&) = delete;

  /// Solves; returns Ceres' summary.
  ceres::Solver::Summary solve(const EstimatorSettings& settings) {
    ceres::Solver::Options options;
    options.minimizer_type = ceres::TRUST_REGION;
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (std::size_t s = 0; s < models_.size(); ++s) ordering->AddElementToGroup(state(s), 0);
    if (!theta_.empty()) ordering->AddElementToGroup(theta_.data(), 1);
    options.linear_solver_ordering = ordering;
    options.num_threads = settings.threads;
    options.max_num_iterations = settings.max_iterations;
    options.function_tolerance = 1.0e-12;
    options.parameter_tolerance = 1.0e-12;
    options.gradient_tolerance = 1.0e-14;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    StatisticallyConverged converged([this] {
      for (const std::size_t i : on_bounds()) {
        if (std::find(held_.begin(), held_.end(), i) == held_.end()) return true;
      }
      return false;
    });
    options.callbacks.push_back(&converged);
    options.update_state_every_iteration = true;
    ceres::Solver::Summary summary;
    ceres::Solve(options, problem_.get(), &summary);
    stopped_on_bound_ = converged.stopped_on_bound();
    return summary;
  }

  /// True when the last solve stopped on a coordinate reaching a bound: not converged, the
  /// caller decides whether to hold it there and goes on.
  [[nodiscard]] bool stopped_on_bound() const noexcept { return stopped_on_bound_; }

  /// The states of the segments (normalised), to start another fit from.
  [[nodiscard]] std::size_t state_size() const noexcept { return context_.scaling.size; }

  /// 1/2 sum of squared residuals at the current values.
  [[nodiscard]] double cost() const {
    double c = 0.0;
    ceres::Problem::EvaluateOptions options;
    problem_->Evaluate(options, &c, nullptr, nullptr, nullptr);
    return c;
  }

  /// Holds the coordinates `indices` of theta at their present values (parameters on a bound,
  /// the parameter of a profile fit); an empty list frees them all.
  void hold(const std::vector<std::size_t>& indices) {
    if (theta_.empty()) return;
    held_ = indices;
    if (indices.empty()) {
      problem_->SetManifold(theta_.data(), nullptr);
      return;
    }
    if (indices.size() == theta_.size()) {
      problem_->SetParameterBlockConstant(theta_.data());
      return;
    }
    problem_->SetParameterBlockVariable(theta_.data());
    std::vector<int> constant(indices.begin(), indices.end());
    problem_->SetManifold(theta_.data(),
                          new ceres::SubsetManifold(static_cast<int>(theta_.size()), constant));
  }
  [[nodiscard]] const std::vector<std::size_t>& held() const noexcept { return held_; }

  /// d cost / d theta at the present values, the held coordinates included (one Jacobian
  /// evaluation, segment states held).
  [[nodiscard]] std::vector<double> theta_gradient() {
    const std::vector<std::size_t> held = held_;
    hold({});
    double cost = 0.0;
    std::vector<double> gradient;
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = {theta_.data()};
    problem_->Evaluate(options, &cost, nullptr, &gradient, nullptr);
    hold(held);
    return gradient;
  }

  /// Coordinates of theta on a bound of their search interval.
  [[nodiscard]] std::vector<std::size_t> on_bounds() const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      const ContinuousParameter& c = free_.continuous[i];
      const double lo = c.theta(c.resolved.lower), hi = c.theta(c.resolved.upper);
      const double tolerance = 1.0e-6 * (hi - lo);
      if (theta_[i] - lo < tolerance || hi - theta_[i] < tolerance) out.push_back(i);
    }
    return out;
  }

  std::vector<double>& theta() noexcept { return theta_; }
  std::vector<double>& states() noexcept { return states_; }
  [[nodiscard]] const FitContext& context() const noexcept { return context_; }
  [[nodiscard]] std::size_t segments() const noexcept { return models_.size(); }
  [[nodiscard]] std::size_t residual_count() const noexcept {
    return models_.size() * context_.compared_rows() * context_.weights.count();
  }

  /// The Fisher information of theta with every segment's state marginalised (Schur
  /// complement per segment: A^T A - A^T B (B^T B)^+ B^T A), per-output sums of squared
  /// residuals.
  struct Information {
    Eigen::MatrixXd matrix;
    std::vector<double> squares;  // per output channel
    /// Per segment, d z / d theta of its best state for a given theta (-B^+ A): how the
    /// segment states follow a change of the parameters, to the first order.
    std::vector<Eigen::MatrixXd> state_response;
  };
  [[nodiscard]] Information information() const {
    const std::size_t p = theta_.size();
    const std::size_t nz = context_.scaling.size;
    const std::size_t outputs = context_.weights.count();
    Information info{Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p)),
                     std::vector<double>(outputs, 0.0), {}};
    for (std::size_t s = 0; s < models_.size(); ++s) {
      const std::size_t m = models_[s].residual_count();
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a(m, p), b(m, nz);
      Eigen::VectorXd r(m);
      std::vector<double> dummy(1, 0.0);  // the held block of a fit without free parameters
      double* jacobians[2] = {p > 0 ? a.data() : nullptr, b.data()};
      const double* parameters[2] = {p > 0 ? theta_.data() : dummy.data(), state(s)};
      ceres::DynamicNumericDiffCostFunction<SegmentModel, ceres::CENTRAL> central(
          &models_[s], ceres::DO_NOT_TAKE_OWNERSHIP);
      central.AddParameterBlock(static_cast<int>(std::max<std::size_t>(p, 1)));
      central.AddParameterBlock(static_cast<int>(nz));
      central.SetNumResiduals(static_cast<int>(m));
      if (!central.Evaluate(parameters, r.data(), jacobians)) continue;
      for (std::size_t i = 0; i < m; ++i) info.squares[i % outputs] += r[static_cast<Eigen::Index>(i)] * r[static_cast<Eigen::Index>(i)];
      if (p == 0) continue;
      const Eigen::MatrixXd bm = b;
      const Eigen::MatrixXd am = a;
      // A minus its projection on B's columns (the part the segment's own state cannot
      // explain), by a rank-revealing QR (a direction of the state the segment does not
      // see is simply not projected out).
      const Eigen::MatrixXd projection = bm.colPivHouseholderQr().solve(am);
      const Eigen::MatrixXd a_perp = am - bm * projection;
      info.matrix += a_perp.transpose() * a_perp;
      info.state_response.resize(models_.size());
      info.state_response[s] = -projection;
    }
    return info;
  }

 private:
  double* state(std::size_t s) { return &states_[s * context_.scaling.size]; }
  const double* state(std::size_t s) const { return &states_[s * context_.scaling.size]; }

  void build_problem() {
    ceres::Problem::Options options;
    options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_ = std::make_unique<ceres::Problem>(options);
    ceres::NumericDiffOptions diff;
    const std::vector<double> theta_copy = theta_;
    if (theta_.empty()) theta_.push_back(0.0);  // Ceres needs a block; a dummy held constant
    for (std::size_t s = 0; s < models_.size(); ++s) {
      // Forward differences while iterating (half the evaluations of central ones; the
      // Gauss-Newton step needs no more), central ones for the information at the end.
      auto cost = std::make_unique<ceres::DynamicNumericDiffCostFunction<SegmentModel, ceres::FORWARD>>(
          &models_[s], ceres::DO_NOT_TAKE_OWNERSHIP, diff);
      cost->AddParameterBlock(static_cast<int>(theta_.size()));
      cost->AddParameterBlock(static_cast<int>(context_.scaling.size));
      cost->SetNumResiduals(static_cast<int>(models_[s].residual_count()));
      problem_->AddResidualBlock(cost.get(), nullptr, theta_.data(), state(s));
      costs_.push_back(std::move(cost));
    }
    if (theta_copy.empty()) {
      problem_->SetParameterBlockConstant(theta_.data());
      theta_.clear();
      return;
    }
    for (std::size_t i = 0; i < free_.continuous.size(); ++i) {
      const ContinuousParameter& c = free_.continuous[i];
      problem_->SetParameterLowerBound(theta_.data(), static_cast<int>(i), c.theta(c.resolved.lower));
      problem_->SetParameterUpperBound(theta_.data(), static_cast<int>(i), c.theta(c.resolved.upper));
    }
  }

  const FreeParameters& free_;
  FitContext context_;
  std::vector<double> theta_;
  std::vector<double> states_;
  std::deque<SegmentModel> models_;  // stable addresses: the cost functions point at them
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<std::size_t> held_;
  bool stopped_on_bound_ = false;
};

/// The sub-step count the simulator's adaptive rule would pick for the log's stiffest row
/// (measured position and pressures, the command held): the fit uses it throughout.
int substeps_for_log(const sim::Scenario& rig, const ExperimentLog& log) {
  sim::Scenario scenario = rig;
  scenario.reference = sim::SineReference{0.0, 0.0, 0.0, 0.0};
  scenario.disturbance = sim::DisturbanceSpec{};
  scenario.open_loop = false;
  scenario.simulation.control_period_s = log.sample_period_s;
  scenario.simulation.duration_s = log.sample_period_s;
  const sim::Simulator simulator = sim::Assembly(scenario).simulator();
  int most = scenario.simulation.plant_substeps;
  if (!scenario.simulation.adaptive_substeps) return most;
  const model::Plant& plant = simulator.plant();
  model::PlantState x = plant.rest_state(0.0);
  const double spool_gain =
      rig.plant.valve.max_spool_travel_m / rig.plant.valve.max_control_voltage_V;
  for (std::size_t i = 0; i < log.rows(); ++i) {
    x.position() = log.position_m[i] - rig.sensors.position.offset;
    if (log.has_pressures()) {
      x.pressure1() = log.pressure1_Pa[i] - rig.sensors.pressure1.offset;
      x.pressure2() = log.pressure2_Pa[i] - rig.sensors.pressure2.offset;
    }
    x.spool_position() = spool_gain * std::clamp(log.command_V[i], -rig.plant.valve.max_control_voltage_V,
                                                 rig.plant.valve.max_control_voltage_V);
    most = std::max(most, simulator.substeps_for(x, log.command_V[i]));
  }
  return most;
}

/// Rises of the normalised cost 2 (cost - best) / s^2 above the best.
double rise(double cost, double best, double variance_factor) {
  return 2.0 * (cost - best) / variance_factor;
}

}  // namespace

IdentificationResult estimate(const sim::Scenario& rig_in, const ExperimentLog& log,
                              const EstimatorSettings& settings) {
  const auto began = std::chrono::steady_clock::now();
  if (!rig_in.identify) throw std::invalid_argument("the rig file has no [identify] table");
  const sim::IdentifySpec& spec = *rig_in.identify;
  sim::Scenario rig = rig_in;
  rig.simulation.control_period_s = log.sample_period_s;
  const FreeParameters free = detail::resolve_free_parameters(rig);
  (void)output_noise(rig.sensors);  // a channel without noise is refused before any work

  const auto segment_samples =
      static_cast<std::size_t>(std::llround(spec.segment_s / log.sample_period_s));
  const auto skipped = static_cast<std::size_t>(std::ceil(free.max_latency_periods));
  constexpr std::size_t kMinComparedRows = 10;
  if (segment_samples < skipped + kMinComparedRows) {
    throw std::invalid_argument(fmt::format(
        "identify.segment_s = {:g} s is {} samples of the log; a segment needs at least {} (the "
        "largest latency tried, {:g} periods, and {} rows to compare)",
        spec.segment_s, segment_samples, skipped + kMinComparedRows, free.max_latency_periods,
        kMinComparedRows));
  }
  const auto max_segments =
      static_cast<std::size_t>(std::max(2.0, std::floor(spec.max_fitted_s / spec.segment_s)));
  const std::vector<std::size_t> starts = segment_starts(log.rows(), segment_samples, max_segments);
  if (starts.size() < 2) {
    throw std::invalid_argument(fmt::format(
        "the log's {} rows hold {} segment(s) of {} samples (identify.segment_s = {:g} s); the "
        "fit needs at least 2",
        log.rows(), starts.size(), segment_samples, spec.segment_s));
  }
  const int log_substeps = substeps_for_log(rig, log);
  // The sub-steps of a fit: the log's stiffest state, and the spool of its parameters with a
  // margin (2 of RK4's 2.785); a fit is redone when its estimate needs more than it had.
  constexpr double kFitStepTimesRate = 2.0;
  const auto substeps_at = [&](std::span<const double> theta) {
    sim::Scenario at = rig;
    free.apply(theta, at);
    return std::max(log_substeps, detail::spool_substeps(at.plant.valve, log.sample_period_s,
                                                         kFitStepTimesRate));
  };
  // A first fit on every k-th segment (at most kCoarseSegments): the long way from the start
  // values is walked on a fraction of the data, the last iterations on all of it.
  constexpr std::size_t kCoarseSegments = 40;
  std::vector<std::size_t> coarse;
  const std::size_t stride = (starts.size() + kCoarseSegments - 1) / kCoarseSegments;
  for (std::size_t i = 0; i < starts.size(); i += stride) coarse.push_back(starts[i]);

  IdentificationResult result;
  const auto solve_once = [&](SegmentFit& fit) {
    const ceres::Solver::Summary summary = fit.solve(settings);
    result.iterations += static_cast<std::int64_t>(summary.iterations.size());
    result.termination = summary.BriefReport();
  };
  // Levenberg-Marquardt with bounds projects its steps onto the box: with a parameter pushed
  // against a bound every step is cut short there and the fit crawls (a quarter of the
  // predicted decrease per step, for dozens of steps). A parameter that reaches a bound is
  // therefore held there and the others refitted; a held parameter whose gradient points back
  // into its interval is released again (an active-set rule), so a bound reached on the coarse
  // fit does not stick on the full one.
  const auto solve = [&](SegmentFit& fit) {
    fit.hold(fit.on_bounds());
    solve_once(fit);
    for (std::size_t round = 0; round < 2 * fit.theta().size(); ++round) {
      const std::vector<double> gradient = fit.theta_gradient();
      std::vector<std::size_t> held;
      bool changed = false;
      for (const std::size_t i : fit.on_bounds()) {
        const ContinuousParameter& c = free.continuous[i];
        const bool at_lower = fit.theta()[i] - c.theta(c.resolved.lower) <
                              c.theta(c.resolved.upper) - fit.theta()[i];
        const bool pushed_out = at_lower ? gradient[i] > 0.0 : gradient[i] < 0.0;
        const bool was_held =
            std::find(fit.held().begin(), fit.held().end(), i) != fit.held().end();
        if (pushed_out) held.push_back(i);
        changed = changed || pushed_out != was_held;
      }
      changed = changed || held.size() != fit.held().size();
      // A solve stopped on a bound has not converged: with the same held set (the coordinate
      // on the bound is pulled back inside) it goes on from there. Ending the fit then left it
      // hundreds of chi-square units above its optimum (coverage draw 3 of
      // docs/identification.md, latency 1.38 periods for 2: the profile check found it).
      if (!changed && !fit.stopped_on_bound()) break;
      fit.hold(held);
      solve_once(fit);
    }
  };
  std::vector<double> theta(free.continuous.size(), 0.0);
  if (coarse.size() < starts.size()) {
    SegmentFit first(rig, log, free, coarse, segment_samples, substeps_at(theta), theta);
    solve(first);
    theta = first.theta();
  }
  std::unique_ptr<SegmentFit> best;
  // Refit while the estimate's spool needs more sub-steps than the fit had (at most twice).
  for (int round = 0; round < 3; ++round) {
    const int substeps = substeps_at(theta);
    if (best && substeps <= best->context().base.simulation.plant_substeps) break;
    auto next = std::make_unique<SegmentFit>(rig, log, free, starts, segment_samples, substeps,
                                             theta);
    if (best) next->states() = best->states();  // the same segments: start from their states
    best = std::move(next);
    solve(*best);
    theta = best->theta();
  }
  SegmentFit& fit = *best;
  const double best_cost = fit.cost();
  result.cost = best_cost;
  result.segments = static_cast<std::int64_t>(fit.segments());
  result.segment_samples = static_cast<std::int64_t>(segment_samples);
  result.residuals = static_cast<std::int64_t>(fit.residual_count());
  const std::size_t p = free.continuous.size();
  const double unknowns = static_cast<double>(p + fit.segments() * fit.context().scaling.size);
  result.residual_variance_factor =
      2.0 * best_cost / std::max(1.0, static_cast<double>(result.residuals) - unknowns);
  const double s2 = result.residual_variance_factor;

  // --- uncertainty -------------------------------------------------------------------------
  const auto information = fit.information();
  const std::size_t outputs = fit.context().weights.count();
  const double rows_per_output = static_cast<double>(fit.residual_count() / outputs);
  for (const double sq : information.squares) result.normalised_rms.push_back(std::sqrt(sq / rows_per_output));
  std::vector<double> theta_hat = fit.theta();
  std::vector<bool> at_bound(p, false);
  for (std::size_t i = 0; i < p; ++i) {
    const ContinuousParameter& c = free.continuous[i];
    const double lo = c.theta(c.resolved.lower), hi = c.theta(c.resolved.upper);
    const double tolerance = 1.0e-6 * (hi - lo);
    at_bound[i] = theta_hat[i] - lo < tolerance || hi - theta_hat[i] < tolerance;
  }
  std::vector<Eigen::Index> interior;
  for (std::size_t i = 0; i < p; ++i) {
    if (!at_bound[i]) interior.push_back(static_cast<Eigen::Index>(i));
  }
  const auto n = static_cast<Eigen::Index>(interior.size());
  Eigen::MatrixXd fisher(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) fisher(a, b) = information.matrix(interior[static_cast<std::size_t>(a)], interior[static_cast<std::size_t>(b)]);
  }
  // Covariance s^2 F^-1 through the eigen-decomposition of the scaled information (the
  // correlation-like matrix D^-1/2 F D^-1/2): its small eigenvalues are the directions the
  // data cannot tell.
  Eigen::VectorXd d = fisher.diagonal().cwiseMax(1e-300).cwiseSqrt();
  const Eigen::MatrixXd scaled = d.asDiagonal().inverse() * fisher * d.asDiagonal().inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  const Eigen::VectorXd lambda = eigen.eigenvalues().cwiseMax(1e-300);
  const Eigen::MatrixXd covariance_scaled =
      eigen.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  const Eigen::MatrixXd covariance =
      s2 * d.asDiagonal().inverse() * covariance_scaled * d.asDiagonal().inverse();

  std::vector<double> sigma_theta(p, 0.0);
  for (Eigen::Index a = 0; a < n; ++a) {
    sigma_theta[static_cast<std::size_t>(interior[static_cast<std::size_t>(a)])] = std::sqrt(std::max(0.0, covariance(a, a)));
  }
  // The covariance of the keys' values, G C G^T with G = d value / d theta (diagonal but for
  // the static friction, which is Coulomb's plus the excess the fit estimates).
  Eigen::MatrixXd slopes = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) {
      slopes(a, b) =
          free.key_slope(theta_hat, static_cast<std::size_t>(interior[static_cast<std::size_t>(a)]),
                         static_cast<std::size_t>(interior[static_cast<std::size_t>(b)]));
    }
  }
  const Eigen::MatrixXd value_covariance = slopes * covariance * slopes.transpose();
  std::vector<double> sigma_value(p, 0.0);
  for (Eigen::Index a = 0; a < n; ++a) {
    sigma_value[static_cast<std::size_t>(interior[static_cast<std::size_t>(a)])] =
        std::sqrt(std::max(0.0, value_covariance(a, a)));
  }
  result.correlation.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < p; ++i) result.correlation[i][i] = 1.0;
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) {
      if (a == b) continue;
      const double denominator = std::sqrt(value_covariance(a, a) * value_covariance(b, b));
      result.correlation[static_cast<std::size_t>(interior[static_cast<std::size_t>(a)])]
                        [static_cast<std::size_t>(interior[static_cast<std::size_t>(b)])] =
          denominator > 0.0 ? value_covariance(a, b) / denominator : 0.0;
    }
  }
  for (std::size_t i = 0; i < p; ++i) {
    const ContinuousParameter& c = free.continuous[i];
    ParameterEstimate e;
    e.key = c.key.key;
    e.unit = c.key.unit;
    e.what = c.what;
    e.start = c.key.start;
    e.estimate = free.key_value(theta_hat, i);
    e.lower_bound = c.key.lower;
    e.upper_bound = c.key.upper;
    e.at_bound = at_bound[i];
    e.logarithmic = c.logarithmic;
    e.standard_error = sigma_value[i];
    if (c.latency) e.what = "I/O latency";
    if (e.at_bound) {
      e.lower95 = e.upper95 = e.estimate;
    } else if (c.logarithmic) {
      e.lower95 = c.value(theta_hat[i] - kZ95 * sigma_theta[i]);
      e.upper95 = c.value(theta_hat[i] + kZ95 * sigma_theta[i]);
    } else {
      e.lower95 = e.estimate - kZ95 * e.standard_error;
      e.upper95 = e.estimate + kZ95 * e.standard_error;
    }
    result.parameters.push_back(std::move(e));
  }

  // --- identifiability -----------------------------------------------------------------------
  const auto key_of = [&](Eigen::Index a) {
    return free.continuous[static_cast<std::size_t>(interior[static_cast<std::size_t>(a)])].key.key;
  };
  for (std::size_t i = 0; i < p; ++i) {
    if (!at_bound[i]) continue;
    const auto& e = result.parameters[i];
    const ContinuousParameter& c = free.continuous[i];
    if (c.stribeck_excess) {
      const bool none =
          theta_hat[i] - c.theta(c.resolved.lower) < c.theta(c.resolved.upper) - theta_hat[i];
      result.findings.push_back(
          {"at_bound",
           {e.key},
           fmt::format("{} ({}) ended {} ({:g} N above the Coulomb friction; the fit estimates "
                       "the excess static - Coulomb within [{:g}, {:g}] N): the data push it "
                       "beyond; its value is not estimated (fix it, or free the Coulomb "
                       "friction alone)",
                       e.key, e.what,
                       none ? "at the Coulomb friction: no Stribeck peak"
                            : "at the largest excess over Coulomb its interval allows",
                       c.value(theta_hat[i]), c.resolved.lower, c.resolved.upper)});
      continue;
    }
    result.findings.push_back(
        {"at_bound", {e.key},
         fmt::format("{} ({}) ended on a bound of its interval [{:g}, {:g}] {}: the data push it "
                     "beyond; its value is not estimated (widen the interval or fix it)",
                     e.key, e.what, e.lower_bound, e.upper_bound, e.unit)});
  }
  // Directions of the scaled information that carry almost nothing: the combination the log
  // cannot tell. A pair of log-scaled parameters that move together along it enters only as
  // their ratio (bulk modulus and dead volume), a pair moving oppositely only as their product.
  constexpr double kInseparableEigenvalue = 1.0e-6;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (lambda[k] / lambda.maxCoeff() > kInseparableEigenvalue) continue;
    const Eigen::VectorXd v = eigen.eigenvectors().col(k);
    std::vector<Eigen::Index> involved;
    for (Eigen::Index a = 0; a < n; ++a) {
      if (std::abs(v[a]) > 0.3) involved.push_back(a);
    }
    std::vector<std::string> keys;
    for (const auto a : involved) keys.push_back(key_of(a));
    std::string how = fmt::format("only a combination of them is determined (information "
                                  "eigenvalue {:.2g} of the largest)",
                                  lambda[k] / lambda.maxCoeff());
    if (involved.size() == 2) {
      const auto& c0 = free.continuous[static_cast<std::size_t>(interior[static_cast<std::size_t>(involved[0])])];
      const auto& c1 = free.continuous[static_cast<std::size_t>(interior[static_cast<std::size_t>(involved[1])])];
      if (c0.logarithmic && c1.logarithmic) {
        how = v[involved[0]] * v[involved[1]] > 0.0
                  ? fmt::format("they enter the data only as their ratio {} / {}", keys[0], keys[1])
                  : fmt::format("they enter the data only as their product {} x {}", keys[0], keys[1]);
      }
    }
    result.findings.push_back(
        {"inseparable", keys,
         fmt::format("the log cannot separate {}: {}; fix all but one of them at their data-sheet "
                     "values",
                     fmt::join(keys, " and "), how)});
  }
  constexpr double kStrongCorrelation = 0.95;
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = a + 1; b < n; ++b) {
      const double r = result.correlation[static_cast<std::size_t>(interior[static_cast<std::size_t>(a)])][static_cast<std::size_t>(interior[static_cast<std::size_t>(b)])];
      if (std::abs(r) < kStrongCorrelation) continue;
      result.findings.push_back(
          {"correlated", {key_of(a), key_of(b)},
           fmt::format("{} and {} are correlated {:+.3f}: the log separates them poorly (their "
                       "intervals are wide together, not each alone)",
                       key_of(a), key_of(b), r)});
    }
  }
  constexpr double kPoorRelativeError = 0.5;
  for (std::size_t i = 0; i < p; ++i) {
    const auto& e = result.parameters[i];
    if (e.at_bound) continue;
    const double width = e.upper95 - e.lower95;
    const double relative = width / (2.0 * std::max(std::abs(e.estimate), 1e-300));
    if (relative > kPoorRelativeError) {
      result.findings.push_back(
          {"poorly_determined", {e.key},
           fmt::format("{} ({}) is poorly determined by this log: 95 % interval [{:.4g}, {:.4g}] "
                       "{} around {:.4g}",
                       e.key, e.what, e.lower95, e.upper95, e.unit, e.estimate)});
    }
  }
  const double bandwidth_Hz = detail::excitation_bandwidth_Hz(log.command_V, log.sample_period_s);
  const auto& identified_valve = rig.plant.valve;
  if (identified_valve.dynamics == model::ValveDynamics::kSecondOrder) {
    double spool_rad_per_s = identified_valve.natural_frequency_rad_per_s;
    for (std::size_t i = 0; i < p; ++i) {
      if (free.continuous[i].resolved.key == "plant.valve.natural_frequency_rad_per_s") {
        spool_rad_per_s = result.parameters[i].estimate;
      }
    }
    const double spool_Hz = spool_rad_per_s / (2.0 * 3.141592653589793);
    constexpr double kBandwidthMargin = 3.0;
    if (spool_Hz > kBandwidthMargin * bandwidth_Hz) {
      result.findings.push_back(
          {"excitation", {"plant.valve.natural_frequency_rad_per_s", "plant.valve.damping_ratio"},
           fmt::format("the spool's natural frequency ({:.3g} Hz) lies more than {:g} times above "
                       "the excitation's bandwidth (the command's highest line: {:.3g} Hz): the "
                       "log tells little of the spool's dynamics",
                       spool_Hz, kBandwidthMargin, bandwidth_Hz)});
    }
  }

  // --- profile check ------------------------------------------------------------------------
  // The fit redone with one parameter held at each end of its Fisher interval: the latency
  // when it is free (its cost is the least likely to be quadratic: the predicted measurements
  // interpolate between instants), else the parameter most entangled with the others. Each
  // profile fit starts where the quadratic model puts its optimum (the others moved by their
  // regression on the held one, the segment states by their response to that) and is given a
  // third of the iterations: a profile cost not fully minimised is too high, so a rise found
  // too large errs on the side of calling the interval too wide, never too narrow.
  if (settings.profile_check && n > 0) {
    std::size_t index = 0;
    std::optional<Eigen::Index> chosen_interior;
    if (free.latency_index && !at_bound[*free.latency_index]) {
      index = *free.latency_index;
    } else {
      double most = -1.0;
      for (Eigen::Index a = 0; a < n; ++a) {
        double largest = 0.0;
        for (Eigen::Index b = 0; b < n; ++b) {
          if (a != b) {
            largest = std::max(largest, std::abs(covariance(a, b)) /
                                            std::sqrt(covariance(a, a) * covariance(b, b)));
          }
        }
        if (largest > most) {
          most = largest;
          index = static_cast<std::size_t>(interior[static_cast<std::size_t>(a)]);
        }
      }
    }
    for (Eigen::Index a = 0; a < n; ++a) {
      if (static_cast<std::size_t>(interior[static_cast<std::size_t>(a)]) == index) chosen_interior = a;
    }
    const std::vector<double> states_hat = fit.states();
    const std::vector<std::size_t> held_at_estimate = fit.held();
    EstimatorSettings profile_settings = settings;
    profile_settings.max_iterations = std::max(5, settings.max_iterations / 3);
    {
      const ContinuousParameter& c = free.continuous[index];
      ProfileCheck check;
      check.key = c.key.key;
      const double lo = c.theta(c.resolved.lower), hi = c.theta(c.resolved.upper);
      const auto profile_at = [&](double theta_k) {
        const double shift = std::clamp(theta_k, lo, hi) - theta_hat[index];
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p));
        for (Eigen::Index a = 0; a < n; ++a) {
          const auto j = interior[static_cast<std::size_t>(a)];
          delta[j] = covariance(a, *chosen_interior) / covariance(*chosen_interior, *chosen_interior) * shift;
        }
        delta[static_cast<Eigen::Index>(index)] = shift;
        fit.theta() = theta_hat;
        fit.states() = states_hat;
        for (std::size_t i = 0; i < p; ++i) {
          const ContinuousParameter& ci = free.continuous[i];
          fit.theta()[i] = std::clamp(theta_hat[i] + delta[static_cast<Eigen::Index>(i)],
                                      ci.theta(ci.resolved.lower), ci.theta(ci.resolved.upper));
        }
        const std::size_t nz = fit.context().scaling.size;
        for (std::size_t seg = 0; seg < information.state_response.size(); ++seg) {
          const Eigen::VectorXd dz = information.state_response[seg] * delta;
          for (std::size_t k = 0; k < nz; ++k) fit.states()[seg * nz + k] += dz[static_cast<Eigen::Index>(k)];
        }
        std::vector<std::size_t> held = held_at_estimate;
        held.push_back(index);
        fit.hold(held);
        const ceres::Solver::Summary summary = fit.solve(profile_settings);
        result.iterations += static_cast<std::int64_t>(summary.iterations.size());
        return rise(fit.cost(), best_cost, s2);
      };
      // The key's values at the profile's ends (the static friction: Coulomb's estimate plus
      // the excess held there).
      const auto key_at = [&](double theta_k) {
        std::vector<double> at = theta_hat;
        at[index] = std::clamp(theta_k, lo, hi);
        return free.key_value(at, index);
      };
      check.lower = key_at(theta_hat[index] - kZ95 * sigma_theta[index]);
      check.upper = key_at(theta_hat[index] + kZ95 * sigma_theta[index]);
      check.rise_at_lower = profile_at(theta_hat[index] - kZ95 * sigma_theta[index]);
      check.rise_at_upper = profile_at(theta_hat[index] + kZ95 * sigma_theta[index]);
      constexpr double kLowestRise = 2.0, kHighestRise = 6.0;
      check.consistent = check.rise_at_lower >= kLowestRise &&
                         check.rise_at_lower <= kHighestRise &&
                         check.rise_at_upper >= kLowestRise && check.rise_at_upper <= kHighestRise;
      if (!check.consistent) {
        result.findings.push_back(
            {"profile", {check.key},
             fmt::format("the likelihood profile of {} disagrees with its Fisher interval: "
                         "holding it at the interval's ends raises the cost by {:.2f} and {:.2f} "
                         "(3.84 expected): its interval is {}",
                         check.key, check.rise_at_lower, check.rise_at_upper,
                         std::min(check.rise_at_lower, check.rise_at_upper) < kLowestRise
                             ? "too narrow"
                             : "too wide")});
      }
      result.profile_checks.push_back(std::move(check));
    }
    fit.hold(held_at_estimate);
    fit.theta() = theta_hat;
    fit.states() = states_hat;
  }

  result.identified = rig_in;
  free.apply(theta_hat, result.identified);
  if (free.latency_index) {
    // Whole periods as the sensors' delay_samples, the fraction as their delay_s.
    sim::set_latency_periods(result.identified, free.latency_periods(theta_hat));
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return result;
}

}  // namespace hydrosteer::identify
