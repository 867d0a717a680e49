// Header-only helper: write a contact law as an ordinary C++ struct, get the C ABI table for free.
//
//   struct MyLaw {
//     static constexpr const char* name = "my_law";
//     static constexpr const char* version = "1.0.0";
//     static constexpr const char* summary = "what it models";
//     static constexpr creepdem_param_spec params[] = { creepdem::number_param("k", "N/m", 1e4, 0, 1e12, "stiffness") };
//     static constexpr creepdem_history_slot history[] = { {"shear", "m", CREEPDEM_HISTORY_TANGENT_VECTOR} };
//     static std::string check(const double* p);                       // optional: "" when fine
//     static void init_history(const double* p, const creepdem_contact_input& in, double* h);  // optional
//     static void stiffness(const double* p, double& kn, double& ks);   // instantaneous stiffness, N/m
//     static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out);
//     static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h); // optional
//     static void compute_lanes(const creepdem_contact_lanes& lanes);   // optional: compute for arrays (ABI 1.2)
//   };
//   CREEPDEM_CONTACT_PLUGIN(MyLaw)
//
// No exception crosses the C boundary: a throwing check() becomes an error message.
#ifndef CREEPDEM_PLUGIN_HELPER_HPP
#define CREEPDEM_PLUGIN_HELPER_HPP

#include <creepdem/plugin_abi.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <iterator>
#include <string>

// For a law's compute_lanes: the function compiled three times, for the baseline instruction set, for AVX2/FMA
// (x86-64-v3) and for AVX-512 (x86-64-v4), and the loader picks the best the processor runs (GCC on x86-64 ELF;
// elsewhere the macro is empty), so that a plugin built for any x86-64 still computes several contacts at once
// where it can. Compile the file with -ffp-contract=off: fused multiply-adds in a vector clone alone would make
// it differ from compute.
#if defined(__x86_64__) && defined(__ELF__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11 && \
    !defined(__AVX2__)
#define CREEPDEM_LANES_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), flatten))
#else
#define CREEPDEM_LANES_CLONES
#endif

namespace creepdem {

constexpr double kUnbounded = HUGE_VAL;

// A NUMBER parameter; required=false means `def` is used when the key is absent.
constexpr creepdem_param_spec number_param(const char* name, const char* unit, double def, double lo,
                                           double hi, const char* doc, bool required = false) {
  return creepdem_param_spec{name, CREEPDEM_PARAM_NUMBER, unit, def, lo, hi, required ? 1 : 0, doc, nullptr};
}

// A TEXT parameter; pass def = nullptr to make it required.
constexpr creepdem_param_spec text_param(const char* name, const char* def, const char* doc) {
  return creepdem_param_spec{name, CREEPDEM_PARAM_TEXT, "", 0.0, 0.0, 0.0, def ? 0 : 1, doc, def};
}

namespace detail {

inline void write_error(char* err, size_t len, const std::string& msg) {
  if (err && len > 0) std::snprintf(err, len, "%s", msg.c_str());
}

template <class T, class = void> struct has_check : std::false_type {};
template <class T> struct has_check<T, std::void_t<decltype(T::check(nullptr))>> : std::true_type {};
template <class T, class = void> struct has_init : std::false_type {};
template <class T>
struct has_init<T, std::void_t<decltype(T::init_history(nullptr, std::declval<const creepdem_contact_input&>(),
                                                        nullptr))>> : std::true_type {};
template <class T, class = void> struct has_energy : std::false_type {};
template <class T>
struct has_energy<T, std::void_t<decltype(T::stored_energy(nullptr, std::declval<const creepdem_contact_input&>(),
                                                           nullptr))>> : std::true_type {};
template <class T, class = void> struct has_lanes : std::false_type {};
template <class T>
struct has_lanes<T, std::void_t<decltype(T::compute_lanes(std::declval<const creepdem_contact_lanes&>()))>>
    : std::true_type {};
template <class T, class = void> struct has_history : std::false_type {};
template <class T> struct has_history<T, std::void_t<decltype(T::history)>> : std::true_type {};

template <class Law> struct ContactThunks {
  static int check(const double* p, char* err, size_t len) {
    if constexpr (has_check<Law>::value) {
      try {
        std::string msg = Law::check(p);
        if (!msg.empty()) {
          write_error(err, len, msg);
          return 1;
        }
      } catch (const std::exception& e) {
        write_error(err, len, e.what());
        return 1;
      } catch (...) {
        write_error(err, len, "unknown exception in check_params");
        return 1;
      }
    }
    (void)p, (void)err, (void)len;
    return 0;
  }
  static void init(const double* p, const creepdem_contact_input* in, double* h) {
    if constexpr (has_init<Law>::value) Law::init_history(p, *in, h);
    (void)p, (void)in, (void)h;
  }
  static void compute(const double* p, const creepdem_contact_input* in, double* h, creepdem_contact_output* out) {
    Law::compute(p, *in, h, *out);
  }
  // The same law, one call for a block of contacts: the engine's per-contact indirect call was a tenth of
  // the Hooke-box benchmark's time, and Law::compute can be inlined here.
  static void compute_batch(const double* const* p, const creepdem_contact_input* in, double* const* h,
                            creepdem_contact_output* out, int count) {
    for (int c = 0; c < count; ++c) Law::compute(p[c], in[c], h[c], out[c]);
  }
  static void compute_lanes(const creepdem_contact_lanes* lanes) {
    if constexpr (has_lanes<Law>::value) Law::compute_lanes(*lanes);
    (void)lanes;
  }
  static void stiffness(const double* p, double* kn, double* ks) { Law::stiffness(p, *kn, *ks); }
  static double energy(const double* p, const creepdem_contact_input* in, const double* h) {
    if constexpr (has_energy<Law>::value) return Law::stored_energy(p, *in, h);
    (void)p, (void)in, (void)h;
    return 0.0;
  }
  static const creepdem_contact_vtable* vtable() {
    static const creepdem_contact_vtable vt = [] {
      creepdem_contact_vtable v{};
      if constexpr (has_history<Law>::value) {
        v.history_slot_count = static_cast<int>(std::size(Law::history));
        v.history_slots = Law::history;
      }
      v.check_params = &check;
      v.init_history = &init;
      v.compute = &compute;
      v.compute_batch = &compute_batch;
      v.compute_lanes = has_lanes<Law>::value ? &compute_lanes : nullptr;
      v.stiffness = &stiffness;
      v.stored_energy = has_energy<Law>::value ? &energy : nullptr;
      return v;
    }();
    return &vt;
  }
  static const creepdem_plugin_info* info() {
    static const creepdem_plugin_info pi = [] {
      creepdem_plugin_info i{};
      i.abi_major = CREEPDEM_ABI_MAJOR;
      i.abi_minor = CREEPDEM_ABI_MINOR;
      i.struct_size = sizeof(creepdem_plugin_info);
      i.kind = CREEPDEM_KIND_CONTACT;
      i.name = Law::name;
      i.version = Law::version;
      i.summary = Law::summary;
      i.param_count = static_cast<int>(std::size(Law::params));
      i.params = Law::params;
      i.contact = vtable();
      i.stage = nullptr;
      return i;
    }();
    return &pi;
  }
};

}  // namespace detail
}  // namespace creepdem

// Defines the library's one exported entry point for contact law `Law`.
#define CREEPDEM_CONTACT_PLUGIN(Law)                                                      \
  extern "C" CREEPDEM_EXPORT const creepdem_plugin_info* creepdem_plugin_entry(void) {    \
    return ::creepdem::detail::ContactThunks<Law>::info();                                \
  }

#endif  // CREEPDEM_PLUGIN_HELPER_HPP
