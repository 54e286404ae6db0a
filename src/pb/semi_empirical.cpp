#include "pb/semi_empirical.hpp"

#include <fmt/format.h>
#include <muParser.h>

#include <cmath>
#include <regex>
#include <vector>

#include "pb/constants.hpp"
#include "core/error.hpp"

namespace claydem::pb {
namespace {

class WeakOverlapLaw final : public UKdLaw {
 public:
  double u(double kd, double zs) const override {
    return 8.0 * std::tanh(zs / 4.0) * std::exp(-kd);
  }
  bool depends_on_zs() const override { return true; }
  std::string name() const override { return "weak-overlap"; }
};

class StrongOverlapLaw final : public UKdLaw {
 public:
  double u(double kd, double zs) const override {
    return std::min(zs, 2.0 * std::log(constants::pi / kd));
  }
  bool covers(double kd) const override { return kd > 0.0 && kd < constants::pi; }
  bool depends_on_zs() const override { return true; }
  std::string name() const override { return "strong-overlap"; }
};

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

class FormulaLaw final : public UKdLaw {
 public:
  FormulaLaw(const FormulaLaw&) = delete;  // the parsers hold the addresses of kd_, z_, log10kd_
  FormulaLaw& operator=(const FormulaLaw&) = delete;
  explicit FormulaLaw(std::string_view spec) : spec_(spec) {
    std::string rest(spec);
    size_t start = 0;
    while (start <= rest.size()) {
      size_t end = rest.find(';', start);
      if (end == std::string::npos) end = rest.size();
      std::string piece = trim(rest.substr(start, end - start));
      if (!piece.empty()) add_piece(piece);
      start = end + 1;
    }
    if (pieces_.empty()) throw InputError("empty u-Kd formula");
    for (const auto& p : pieces_) depends_on_zs_ |= p.uses_z;
  }

  double u(double kd, double zs) const override {
    for (const auto& p : pieces_) {
      if (kd >= p.kd_min && kd <= p.kd_max) {
        kd_ = kd;
        z_ = zs;
        log10kd_ = std::log10(kd);
        double value;
        try {
          value = p.parser->Eval();
        } catch (const mu::Parser::exception_type& e) {
          throw InputError(fmt::format("u-Kd formula '{}': {}", p.text, e.GetMsg()));
        }
        return p.is_log10 ? std::pow(10.0, value) : value;
      }
    }
    throw InputError(fmt::format("u-Kd formula '{}' does not cover Kd = {:.6g}", spec_, kd));
  }
  bool covers(double kd) const override {
    for (const auto& p : pieces_)
      if (kd >= p.kd_min && kd <= p.kd_max) return true;
    return false;
  }
  bool depends_on_zs() const override { return depends_on_zs_; }
  std::string name() const override { return spec_; }

 private:
  struct Piece {
    std::string text;
    bool is_log10 = false;
    bool uses_z = false;
    double kd_min = 0.0, kd_max = HUGE_VAL;
    std::unique_ptr<mu::Parser> parser;
  };

  void add_piece(const std::string& piece) {
    static const std::regex form(
        R"(^\s*(u|log10u)\s*=\s*(.+?)(?:\s+for\s+kd\s+in\s*\[\s*([^,\]]+)\s*,\s*([^\]]+)\s*\])?\s*$)");
    std::smatch m;
    if (!std::regex_match(piece, m, form)) {
      throw InputError(
          fmt::format("u-Kd formula piece '{}' must read 'u = EXPR' or 'log10u = EXPR', "
                      "optionally followed by 'for kd in [a, b]'",
                      piece));
    }
    Piece p;
    p.text = piece;
    p.is_log10 = m[1] == "log10u";
    if (m[3].matched) {
      p.kd_min = parse_number(m[3], piece);
      p.kd_max = parse_number(m[4], piece);
      if (!(p.kd_min > 0.0 && p.kd_max > p.kd_min)) {
        throw InputError(
            fmt::format("u-Kd formula piece '{}': the Kd range must have 0 < a < b", piece));
      }
    }
    p.parser = std::make_unique<mu::Parser>();
    try {
      p.parser->DefineVar("kd", &kd_);
      p.parser->DefineVar("z", &z_);
      p.parser->DefineVar("log10kd", &log10kd_);
      p.parser->DefineConst("pi", constants::pi);
      p.parser->SetExpr(m[2].str());
      kd_ = 1.0;
      z_ = 10.0;
      log10kd_ = 0.0;
      p.parser->Eval();  // surfaces syntax errors and unknown names now
      p.uses_z = p.parser->GetUsedVar().count("z") > 0;
    } catch (const mu::Parser::exception_type& e) {
      throw InputError(fmt::format("u-Kd formula piece '{}': {} (variables: kd, z, log10kd)", piece,
                                   e.GetMsg()));
    }
    pieces_.push_back(std::move(p));
  }

  static double parse_number(const std::string& text, const std::string& piece) {
    char* end = nullptr;
    const std::string t = trim(text);
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0') {
      throw InputError(fmt::format("u-Kd formula piece '{}': '{}' is not a number", piece, t));
    }
    return v;
  }

  std::string spec_;
  std::vector<Piece> pieces_;
  bool depends_on_zs_ = false;
  mutable double kd_ = 1.0, z_ = 10.0, log10kd_ = 0.0;
};

}  // namespace

std::unique_ptr<UKdLaw> make_weak_overlap_law() {
  return std::make_unique<WeakOverlapLaw>();
}
std::unique_ptr<UKdLaw> make_strong_overlap_law() {
  return std::make_unique<StrongOverlapLaw>();
}
std::unique_ptr<UKdLaw> make_formula_law(std::string_view spec) {
  return std::make_unique<FormulaLaw>(spec);
}

std::unique_ptr<UKdLaw> make_ukd_law(std::string_view name) {
  if (name == "weak-overlap") return make_weak_overlap_law();
  if (name == "strong-overlap") return make_strong_overlap_law();
  if (name.find('=') == std::string_view::npos) {
    throw InputError(
        fmt::format("u-Kd law '{}' is neither a built-in (weak-overlap, "
                    "strong-overlap) nor a formula 'u = ...' / 'log10u = ...'",
                    name));
  }
  return make_formula_law(name);
}

}  // namespace claydem::pb
