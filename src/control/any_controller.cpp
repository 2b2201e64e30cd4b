#include "hydrosteer/control/any_controller.hpp"

#include "hydrosteer/control/gain_validation.hpp"

#include <type_traits>
#include <utility>

namespace hydrosteer::control {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;
}  // namespace

AnyController make_controller(const ControllerConfig& config,
                              const model::PlantParameters& nominal, double control_period_s,
                              const MeasurementRange& range) {
  return std::visit(Overloaded{
                        [&](const ProportionalGains& g) -> AnyController {
                          return Proportional(g, control_period_s, range);
                        },
                        [&](const PidGains& g) -> AnyController {
                          return Pid(g, nominal, control_period_s, range);
                        },
                        [&](const AbcGains& g) -> AnyController {
                          return Abc(g, nominal, control_period_s, range);
                        },
                        [&](const AbsmcDoGains& g) -> AnyController {
                          return AbsmcDo(g, nominal, control_period_s, range);
                        },
                        [&](const ArcLesoGains& g) -> AnyController {
                          return ArcLeso(g, nominal, control_period_s, range);
                        },
                    },
                    config);
}

namespace {
/// `errors` and the measurement predictor's own rules.
template <class Gains>
std::vector<FieldError> with_predictor(std::vector<FieldError> errors, const Gains& g,
                                       double control_period_s) {
  for (auto& e : validate(predictor_settings(g), control_period_s)) errors.push_back(std::move(e));
  return errors;
}
}  // namespace

std::vector<FieldError> validate(const ControllerConfig& config, double control_period_s) {
  return std::visit(
      Overloaded{
          [&](const PidGains& g) { return validate(g, control_period_s); },
          [&](const AbcGains& g) { return with_predictor(validate(g), g, control_period_s); },
          [&](const AbsmcDoGains& g) {
            return with_predictor(bound_errors(g), g, control_period_s);
          },
          [&](const ArcLesoGains& g) { return validate(g, control_period_s); },
          [&](const auto& g) { return bound_errors(g); },
      },
      config);
}

std::span<const std::string_view> signal_names(const AnyController& controller) noexcept {
  return std::visit(
      [](const auto& c) noexcept {
        using C = std::decay_t<decltype(c)>;
        return std::span<const std::string_view>(C::kSignalNames);
      },
      controller);
}

/// type_name(AnyController) reads the names by index: alternative i of AnyController must be
/// the law whose gains are alternative i of ControllerConfig.
template <std::size_t... I>
constexpr bool same_order(std::index_sequence<I...>) {
  return (std::is_same_v<std::decay_t<decltype(std::declval<std::variant_alternative_t<
                                                    I, AnyController>>().gains())>,
                         std::variant_alternative_t<I, ControllerConfig>> &&
          ...);
}
static_assert(std::variant_size_v<AnyController> == std::variant_size_v<ControllerConfig>);
static_assert(same_order(std::make_index_sequence<std::variant_size_v<ControllerConfig>>{}));

std::string_view type_name(const AnyController& controller) noexcept {
  return controller_type_names()[controller.index()];
}

}  // namespace hydrosteer::control
