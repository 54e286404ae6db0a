#pragma once
// The files of a result folder that hold numbers: e_logp.csv, stages.csv, theory.csv,
// results.h5 and results.xdmf (docs/user-guide.md, "Reading the results").
#include <string>

#include "case/model.hpp"
#include "case/progress.hpp"
#include "case/spec.hpp"

namespace claydem::cases {

// A number as the tables write it: 6 significant digits, "nan" where not finite.
std::string num(double v);
// A CSV field, quoted (RFC 4180) where it holds a comma, a quote or a newline.
std::string csv_field(const std::string& v);
// Writes the whole file or nothing (io::AtomicFile).
void write_text(const std::string& path, const std::string& text);

std::string e_logp_text(const Progress& pr);
std::string stages_text(const Progress& pr, const Model& m);
// With law_column, the void ratio of the case's own law beside the exact PB's.
std::string theory_text(const Model& m, bool law_column);
// results.h5 (written as .tmp, then renamed) and results.xdmf beside it.
void write_results_h5(const std::string& dir, const CaseSpec& spec, const Model& m,
                      const Progress& pr);

}  // namespace claydem::cases
