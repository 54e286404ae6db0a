#pragma once
// Semi-empirical u-Kd relations for a symmetric z:z electrolyte (docs/pb.md, "Semi-empirical
// laws"): the midplane potential u as a function of Kd and the surface potential z (= zs), both
// dimensionless and z-folded. Built in: the weak- and strong-overlap asymptotes. Anything else is
// a user formula.
#include <memory>
#include <string>
#include <string_view>

namespace claydem::pb {

class UKdLaw {
 public:
  virtual ~UKdLaw() = default;
  // Throws InputError where the law is not defined (a Kd outside every piece's range).
  virtual double u(double kd, double zs) const = 0;
  virtual bool covers(double kd) const { return kd > 0.0; }
  virtual bool depends_on_zs() const = 0;
  virtual std::string name() const = 0;
};

// u = 8 tanh(zs/4) exp(-Kd).
std::unique_ptr<UKdLaw> make_weak_overlap_law();
// u = 2 ln(pi / Kd), capped at zs (valid for large zs and small Kd).
std::unique_ptr<UKdLaw> make_strong_overlap_law();
// A user formula, one or more pieces separated by ';':
//   u = EXPR                       or   log10u = EXPR
// each optionally followed by `for kd in [a, b]`. EXPR may use kd, z and log10kd and the
// muParser functions (exp, ln, log10, sqrt, tanh, ...); pi is defined. Example:
//   "log10u = 0.35 - 1.1*log10kd for kd in [0.2, 2]; u = 8*tanh(z/4)*exp(-kd) for kd in [2, 30]"
// Not thread-safe (muParser binds its variables by address).
std::unique_ptr<UKdLaw> make_formula_law(std::string_view spec);
// "weak-overlap", "strong-overlap", or a formula as above.
std::unique_ptr<UKdLaw> make_ukd_law(std::string_view name_or_formula);

}  // namespace claydem::pb
