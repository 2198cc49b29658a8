#pragma once
// A configuration's fields, listed by the configuration itself. Every config a checkpoint
// records (SacConfig, ClassifierConfig, ViceConfig, Judge, TaskRewardConfig, IrfRefreshConfig,
// the pipeline's) has
//
//   template <class V> void visit_fields(V&& v) const;
//
// which calls v(name, field) for each field in declaration order, or v(name, field,
// same_results) for a field that cannot change what is computed (SacConfig::threads gives
// bit-identical results for 1 and 2), so that a record can leave it out. A field of a
// configuration type is visited whole; the visitor recurses into it.
//
// The list is written by hand, so the visit begins with
//   static_assert(field_count<SacConfig>() == 19, "...");
// and a field added to the struct but not to its visit fails to compile rather than silently
// escaping every record (and with it the check that a resumed run is configured as the run
// that wrote its checkpoint: io/config_record.hpp, LirfPipeline::load).
#include <cstddef>
#include <type_traits>
#include <utility>

namespace lirf {

// The tag of a field that does not change the result (see above).
struct SameResults {};
inline constexpr SameResults same_results{};

namespace fields_detail {
// Converts to any type, so T{Any, ..., Any} compiles for as many initialisers as T has direct
// fields (and base classes), and no more: an extra one finds no element to initialise. Brace
// elision never takes it into a nested aggregate, because it converts to the aggregate itself.
struct Any {
  template <class T> operator T() const;  // declared only: used in unevaluated contexts
};
template <class T, std::size_t... I>
constexpr bool brace_constructible(std::index_sequence<I...>) {
  return requires { T{(void(I), Any{})...}; };
}
template <class T, std::size_t N>
constexpr std::size_t count_up() {
  if constexpr (brace_constructible<T>(std::make_index_sequence<N + 1>{})) return count_up<T, N + 1>();
  else return N;
}
}  // namespace fields_detail

// The number of initialisers aggregate T takes: its direct fields, and one for each base class
// (BasicLirfPipelineConfig counts LirfStageConfig as one). Static members do not count.
template <class T>
  requires std::is_aggregate_v<T>
constexpr std::size_t field_count() {
  return fields_detail::count_up<T, 0>();
}

// A configuration that lists its fields (see above).
template <class C>
concept VisitsFields = requires(const C& c) {
  c.visit_fields([](const char*, const auto&, auto&&...) {});
};

}  // namespace lirf
