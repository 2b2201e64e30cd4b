#include "hydrosteer/cvode/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>
#include <string>

namespace hydrosteer::cvode {

struct CvodeIntegrator::Impl {
  // Set for the duration of one advance() call only (the rhs callback needs them); never kept
  // across calls, so the owner of the plant and the disturbance may move between calls.
  const model::Plant* plant = nullptr;
  const sim::Disturbance* disturbance = nullptr;
  double command_V = 0.0;
  double period_start_s = 0.0;  ///< t_k of the period being integrated
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector absolute_tolerance = nullptr;
  SUNMatrix jacobian = nullptr;
  SUNLinearSolver solver = nullptr;
  void* memory = nullptr;
  bool initialised = false;
  double relative_tolerance;

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    model::PlantState x;
    const double* in = N_VGetArrayPointer(y);
    for (int i = 0; i < model::PlantState::kSize; ++i) x[i] = in[i];
    const model::PlantState rate = self->plant->derivative(
        x, model::PlantInput{self->command_V,
                             self->disturbance->evaluate_in_step(t, self->period_start_s).force_N});
    double* out = N_VGetArrayPointer(ydot);
    for (int i = 0; i < model::PlantState::kSize; ++i) out[i] = rate[i];
    return 0;
  }

  ~Impl() {
    if (memory != nullptr) CVodeFree(&memory);
    if (solver != nullptr) SUNLinSolFree(solver);
    if (jacobian != nullptr) SUNMatDestroy(jacobian);
    if (absolute_tolerance != nullptr) N_VDestroy(absolute_tolerance);
    if (y != nullptr) N_VDestroy(y);
    if (context != nullptr) SUNContext_Free(&context);
  }
};

CvodeIntegrator::CvodeIntegrator(double relative_tolerance, double absolute_tolerance_scale)
    : impl_(std::make_unique<Impl>()) {
  if (!(relative_tolerance > 0.0) || !(absolute_tolerance_scale > 0.0)) {
    throw std::invalid_argument("CVODE tolerances must be > 0");
  }
  Impl& s = *impl_;
  s.relative_tolerance = relative_tolerance;
  const auto fail = [](const char* what) { throw std::runtime_error(std::string("CVODE: ") + what); };
  if (SUNContext_Create(nullptr, &s.context) != 0) fail("cannot create context");
  s.y = N_VNew_Serial(model::PlantState::kSize, s.context);
  s.absolute_tolerance = N_VNew_Serial(model::PlantState::kSize, s.context);
  if (s.y == nullptr || s.absolute_tolerance == nullptr) fail("cannot allocate vectors");
  // Absolute tolerances per state, scaled to each state's magnitude (m, m/s, Pa, Pa, m, m/s)
  // times relative_tolerance: position 1 um * rtol/1e-6 etc.
  const double scale = absolute_tolerance_scale * relative_tolerance;
  double* atol = N_VGetArrayPointer(s.absolute_tolerance);
  const double magnitudes[model::PlantState::kSize] = {1.0e-2, 1.0e-1, 1.0e6, 1.0e6, 1.0e-3, 1.0};
  for (int i = 0; i < model::PlantState::kSize; ++i) atol[i] = scale * magnitudes[i];
  s.memory = CVodeCreate(CV_BDF, s.context);
  if (s.memory == nullptr) fail("cannot create solver");
  N_VConst(0.0, s.y);
  if (CVodeInit(s.memory, &Impl::rhs, 0.0, s.y) != CV_SUCCESS) fail("init failed");
  if (CVodeSVtolerances(s.memory, relative_tolerance, s.absolute_tolerance) != CV_SUCCESS) {
    fail("tolerances rejected");
  }
  if (CVodeSetUserData(s.memory, &s) != CV_SUCCESS) fail("user data rejected");
  s.jacobian = SUNDenseMatrix(model::PlantState::kSize, model::PlantState::kSize, s.context);
  s.solver = SUNLinSol_Dense(s.y, s.jacobian, s.context);
  if (s.jacobian == nullptr || s.solver == nullptr) fail("cannot create linear solver");
  if (CVodeSetLinearSolver(s.memory, s.solver, s.jacobian) != CV_SUCCESS) fail("linear solver");
  CVodeSetMaxNumSteps(s.memory, 200000);
}

CvodeIntegrator::~CvodeIntegrator() = default;

bool CvodeIntegrator::advance(const model::Plant& plant, const sim::Disturbance& disturbance,
                              model::PlantState& state, double t0_s, double t1_s,
                              double command_V) noexcept {
  Impl& s = *impl_;
  s.plant = &plant;
  s.disturbance = &disturbance;
  struct Forget {  // the pointers are valid for this call only
    Impl& s;
    ~Forget() { s.plant = nullptr; s.disturbance = nullptr; }
  } forget{s};
  s.command_V = command_V;
  s.period_start_s = t0_s;
  double* y = N_VGetArrayPointer(s.y);
  for (int i = 0; i < model::PlantState::kSize; ++i) y[i] = state[i];
  // The held command jumps at t0: restart the multistep history there.
  if (CVodeReInit(s.memory, t0_s, s.y) != CV_SUCCESS) return false;
  CVodeSetStopTime(s.memory, t1_s);
  sunrealtype reached = t0_s;
  const int flag = CVode(s.memory, t1_s, s.y, &reached, CV_NORMAL);
  if (flag < 0) return false;
  for (int i = 0; i < model::PlantState::kSize; ++i) state[i] = y[i];
  return true;
}

std::unique_ptr<sim::ReferenceIntegrator> make_integrator(double relative_tolerance) {
  return std::make_unique<CvodeIntegrator>(relative_tolerance, 1.0);
}

}  // namespace hydrosteer::cvode
