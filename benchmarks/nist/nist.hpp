// NIST StRD nonlinear regression (https://www.itl.nist.gov/div898/strd/nls/nls_main.shtml): a
// reader for the problem files (<Name>.dat), the models of all 27 problems, and the log relative
// error (LRE) that NIST scores a solver by.
//
//   Problem p = read_problem(".../nist/Misra1a.dat");  // p.warnings: what was accepted anyway
//   const Model& m = model_for(p);  // by name, the file's formula checked; residuals(), rss()
//   visit_model(p.name, [&](auto model) { /* decltype(model)::f<ceres::Jet<...>> */ });
//
// A model is a struct in liekit::nist::models with
//   template <class T> static T f(const T* b, double x)   (b[0] is NIST's b1)
// and NumParams, Name, Text (NIST's formula), Difficulty. Nelson is the one problem with two
// predictors, f(b, x1, x2), and it fits log(y) rather than y (LogResponse): response(),
// residual(), residuals() and rss() apply the log, Problem::y keeps y as printed in the file.
// f works for double and for ceres::Jet: the math functions are called unqualified after
// `using std::exp;` etc., so argument-dependent lookup finds Jet's overloads.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <regex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <vector>

namespace liekit::nist {

// One problem as read from its .dat file.
struct Problem {
  std::string path;        // the file read
  std::string name;        // the file's "Dataset Name", e.g. "Misra1a"
  std::string model_text;  // e.g. "y = b1*(1-exp[-b2*x])": blanks collapsed, "+ e" dropped
  int model_line = 0;      // the line where model_text starts
  std::string difficulty;  // "Lower", "Average" or "Higher"
  int num_params = 0;
  int num_predictors = 1;               // 2 for Nelson
  std::vector<Eigen::VectorXd> starts;  // starts[0] = Start 1 (far), starts[1] = Start 2 (near)
  Eigen::VectorXd certified_params, certified_stddev;
  double certified_rss = 0.0;
  double certified_residual_stddev = 0.0;
  int degrees_of_freedom = 0;  // observations - parameters (see read_problem for a misprint)
  Eigen::VectorXd y;           // response, as printed (Nelson's model fits log y)
  Eigen::VectorXd x;           // predictor (Nelson: x1)
  Eigen::VectorXd x2;          // second predictor: Nelson's x2, empty for the others
  // What the reader accepted but a user should know, "<path>:<line>: <what>" each.
  std::vector<std::string> warnings;

  Eigen::Index num_observations() const { return y.size(); }
};

// ---- models ------------------------------------------------------------------------------------

namespace models {

// Everything but Nelson: one predictor, residual y - f.
struct OnePredictor {
  static constexpr int NumPredictors = 1;
  static constexpr bool LogResponse = false;
};

// Formulas shared by several problems; the named problems below add Name, Text and Difficulty
// (Text differs between problems of one formula, e.g. Chwirut1 writes exp[..], Chwirut2 exp(..)).

// b1*(1-exp[-b2*x])
struct SaturatingExp : OnePredictor {
  static constexpr int NumParams = 2;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return b[0] * (1.0 - exp(-b[1] * x));
  }
};

// exp[-b1*x]/(b2+b3*x)
struct Chwirut : OnePredictor {
  static constexpr int NumParams = 3;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return exp(-b[0] * x) / (b[1] + b[2] * x);
  }
};

// b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)
struct Lanczos : OnePredictor {
  static constexpr int NumParams = 6;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return b[0] * exp(-b[1] * x) + b[2] * exp(-b[3] * x) + b[4] * exp(-b[5] * x);
  }
};

// b1*exp(-b2*x) + b3*exp(-(x-b4)**2/b5**2) + b6*exp(-(x-b7)**2/b8**2)
struct Gauss : OnePredictor {
  static constexpr int NumParams = 8;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    const T u = (x - b[3]) / b[4];
    const T v = (x - b[6]) / b[7];
    return b[0] * exp(-b[1] * x) + b[2] * exp(-(u * u)) + b[5] * exp(-(v * v));
  }
};

// (b1 + b2*x + b3*x**2) / (1 + b4*x + b5*x**2)
struct RationalQuadratic : OnePredictor {
  static constexpr int NumParams = 5;
  template <class T>
  static T f(const T* b, double x) {
    return (b[0] + x * (b[1] + x * b[2])) / (1.0 + x * (b[3] + x * b[4]));
  }
};

// (b1 + b2*x + b3*x**2 + b4*x**3) / (1 + b5*x + b6*x**2 + b7*x**3)
struct RationalCubic : OnePredictor {
  static constexpr int NumParams = 7;
  template <class T>
  static T f(const T* b, double x) {
    return (b[0] + x * (b[1] + x * (b[2] + x * b[3]))) / (1.0 + x * (b[4] + x * (b[5] + x * b[6])));
  }
};

// ---- the 27 problems, in NIST's order: lower, average, then higher difficulty

struct Misra1a : SaturatingExp {
  static constexpr std::string_view Name = "Misra1a", Difficulty = "Lower",
                                    Text = "y = b1*(1-exp[-b2*x])";
};

struct Chwirut2 : Chwirut {
  static constexpr std::string_view Name = "Chwirut2", Difficulty = "Lower",
                                    Text = "y = exp(-b1*x)/(b2+b3*x)";
};

struct Chwirut1 : Chwirut {
  static constexpr std::string_view Name = "Chwirut1", Difficulty = "Lower",
                                    Text = "y = exp[-b1*x]/(b2+b3*x)";
};

struct Lanczos3 : Lanczos {
  static constexpr std::string_view Name = "Lanczos3", Difficulty = "Lower",
                                    Text = "y = b1*exp(-b2*x) + b3*exp(-b4*x) + b5*exp(-b6*x)";
};

inline constexpr std::string_view GaussText =
    "y = b1*exp( -b2*x ) + b3*exp( -(x-b4)**2 / b5**2 ) + b6*exp( -(x-b7)**2 / b8**2 )";

struct Gauss1 : Gauss {
  static constexpr std::string_view Name = "Gauss1", Difficulty = "Lower", Text = GaussText;
};

struct Gauss2 : Gauss {
  static constexpr std::string_view Name = "Gauss2", Difficulty = "Lower", Text = GaussText;
};

struct DanWood : OnePredictor {
  static constexpr std::string_view Name = "DanWood", Difficulty = "Lower", Text = "y = b1*x**b2";
  static constexpr int NumParams = 2;
  template <class T>
  static T f(const T* b, double x) {
    using std::pow;
    return b[0] * pow(x, b[1]);
  }
};

struct Misra1b : OnePredictor {
  static constexpr std::string_view Name = "Misra1b", Difficulty = "Lower",
                                    Text = "y = b1 * (1-(1+b2*x/2)**(-2))";
  static constexpr int NumParams = 2;
  template <class T>
  static T f(const T* b, double x) {
    const T u = 1.0 + 0.5 * x * b[1];
    return b[0] * (1.0 - 1.0 / (u * u));
  }
};

struct Kirby2 : RationalQuadratic {
  static constexpr std::string_view Name = "Kirby2", Difficulty = "Average",
                                    Text = "y = (b1 + b2*x + b3*x**2) / (1 + b4*x + b5*x**2)";
};

struct Hahn1 : RationalCubic {
  static constexpr std::string_view Name = "Hahn1", Difficulty = "Average",
                                    Text =
                                        "y = (b1+b2*x+b3*x**2+b4*x**3) / (1+b5*x+b6*x**2+b7*x**3)";
};

// Two predictors, and the model is for log(y) (natural log): residual log(y) - f.
struct Nelson {
  static constexpr std::string_view Name = "Nelson", Difficulty = "Average",
                                    Text = "log[y] = b1 - b2*x1 * exp[-b3*x2]";
  static constexpr int NumParams = 3;
  static constexpr int NumPredictors = 2;
  static constexpr bool LogResponse = true;
  template <class T>
  static T f(const T* b, double x1, double x2) {
    using std::exp;
    return b[0] - b[1] * x1 * exp(-b[2] * x2);
  }
};

struct MGH17 : OnePredictor {
  static constexpr std::string_view Name = "MGH17", Difficulty = "Average",
                                    Text = "y = b1 + b2*exp[-x*b4] + b3*exp[-x*b5]";
  static constexpr int NumParams = 5;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return b[0] + b[1] * exp(-x * b[3]) + b[2] * exp(-x * b[4]);
  }
};

struct Lanczos1 : Lanczos {
  static constexpr std::string_view Name = "Lanczos1", Difficulty = "Average",
                                    Text = Lanczos3::Text;
};

struct Lanczos2 : Lanczos {
  static constexpr std::string_view Name = "Lanczos2", Difficulty = "Average",
                                    Text = Lanczos3::Text;
};

struct Gauss3 : Gauss {
  static constexpr std::string_view Name = "Gauss3", Difficulty = "Average", Text = GaussText;
};

struct Misra1c : OnePredictor {
  static constexpr std::string_view Name = "Misra1c", Difficulty = "Average",
                                    Text = "y = b1 * (1-(1+2*b2*x)**(-.5))";
  static constexpr int NumParams = 2;
  template <class T>
  static T f(const T* b, double x) {
    using std::sqrt;
    return b[0] * (1.0 - 1.0 / sqrt(1.0 + 2.0 * x * b[1]));
  }
};

struct Misra1d : OnePredictor {
  static constexpr std::string_view Name = "Misra1d", Difficulty = "Average",
                                    Text = "y = b1*b2*x*((1+b2*x)**(-1))";
  static constexpr int NumParams = 2;
  template <class T>
  static T f(const T* b, double x) {
    return b[0] * b[1] * x / (1.0 + b[1] * x);
  }
};

// NIST's arctan is the principal branch, in (-pi/2, pi/2): atan(b3/(x-b4)), not
// atan2(b3, x-b4), which differs by pi for x < b4 (all of Roszman1's x at the solution) and
// would need b1 shifted by one to fit.
struct Roszman1 : OnePredictor {
  static constexpr std::string_view Name = "Roszman1", Difficulty = "Average",
                                    Text = "y = b1 - b2*x - arctan[b3/(x-b4)]/pi";
  static constexpr int NumParams = 4;
  template <class T>
  static T f(const T* b, double x) {
    using std::atan;
    return b[0] - b[1] * x - atan(b[2] / (x - b[3])) / std::numbers::pi;
  }
};

struct ENSO : OnePredictor {
  static constexpr std::string_view Name = "ENSO", Difficulty = "Average",
                                    Text =
                                        "y = b1 + b2*cos( 2*pi*x/12 ) + b3*sin( 2*pi*x/12 ) + "
                                        "b5*cos( 2*pi*x/b4 ) + b6*sin( 2*pi*x/b4 ) + "
                                        "b8*cos( 2*pi*x/b7 ) + b9*sin( 2*pi*x/b7 )";
  static constexpr int NumParams = 9;
  template <class T>
  static T f(const T* b, double x) {
    using std::cos;
    using std::sin;
    const double w = 2.0 * std::numbers::pi * x;
    return b[0] + b[1] * std::cos(w / 12.0) + b[2] * std::sin(w / 12.0) + b[4] * cos(w / b[3]) +
           b[5] * sin(w / b[3]) + b[7] * cos(w / b[6]) + b[8] * sin(w / b[6]);
  }
};

struct MGH09 : OnePredictor {
  static constexpr std::string_view Name = "MGH09", Difficulty = "Higher",
                                    Text = "y = b1*(x**2+x*b2) / (x**2+x*b3+b4)";
  static constexpr int NumParams = 4;
  template <class T>
  static T f(const T* b, double x) {
    return b[0] * (x * x + x * b[1]) / (x * x + x * b[2] + b[3]);
  }
};

struct Thurber : RationalCubic {
  static constexpr std::string_view Name = "Thurber", Difficulty = "Higher",
                                    Text =
                                        "y = (b1 + b2*x + b3*x**2 + b4*x**3) / "
                                        "(1 + b5*x + b6*x**2 + b7*x**3)";
};

struct BoxBOD : SaturatingExp {
  static constexpr std::string_view Name = "BoxBOD", Difficulty = "Higher",
                                    Text = "y = b1*(1-exp[-b2*x])";
};

struct Rat42 : OnePredictor {
  static constexpr std::string_view Name = "Rat42", Difficulty = "Higher",
                                    Text = "y = b1 / (1+exp[b2-b3*x])";
  static constexpr int NumParams = 3;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return b[0] / (1.0 + exp(b[1] - b[2] * x));
  }
};

struct MGH10 : OnePredictor {
  static constexpr std::string_view Name = "MGH10", Difficulty = "Higher",
                                    Text = "y = b1 * exp[b2/(x+b3)]";
  static constexpr int NumParams = 3;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    return b[0] * exp(b[1] / (x + b[2]));
  }
};

struct Eckerle4 : OnePredictor {
  static constexpr std::string_view Name = "Eckerle4", Difficulty = "Higher",
                                    Text = "y = (b1/b2) * exp[-0.5*((x-b3)/b2)**2]";
  static constexpr int NumParams = 3;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    const T u = (x - b[2]) / b[1];
    return b[0] / b[1] * exp(-0.5 * (u * u));
  }
};

struct Rat43 : OnePredictor {
  static constexpr std::string_view Name = "Rat43", Difficulty = "Higher",
                                    Text = "y = b1 / ((1+exp[b2-b3*x])**(1/b4))";
  static constexpr int NumParams = 4;
  template <class T>
  static T f(const T* b, double x) {
    using std::exp;
    using std::pow;
    return b[0] / pow(1.0 + exp(b[1] - b[2] * x), 1.0 / b[3]);
  }
};

struct Bennett5 : OnePredictor {
  static constexpr std::string_view Name = "Bennett5", Difficulty = "Higher",
                                    Text = "y = b1 * (b2+x)**(-1/b3)";
  static constexpr int NumParams = 3;
  template <class T>
  static T f(const T* b, double x) {
    using std::pow;
    return b[0] * pow(b[1] + x, -1.0 / b[2]);
  }
};

}  // namespace models

// All 27 model types, in NIST's order (lower, average, higher difficulty).
using AllModels =
    std::tuple<models::Misra1a, models::Chwirut2, models::Chwirut1, models::Lanczos3,
               models::Gauss1, models::Gauss2, models::DanWood, models::Misra1b, models::Kirby2,
               models::Hahn1, models::Nelson, models::MGH17, models::Lanczos1, models::Lanczos2,
               models::Gauss3, models::Misra1c, models::Misra1d, models::Roszman1, models::ENSO,
               models::MGH09, models::Thurber, models::BoxBOD, models::Rat42, models::MGH10,
               models::Eckerle4, models::Rat43, models::Bennett5>;

// Calls fn(M{}) for the model type M named `name` (exact, case-sensitive), so that generic code
// (e.g. a ceres::AutoDiffCostFunction over M::f) gets the model at compile time. Returns false,
// without calling fn, when no model has that name.
template <class F>
bool visit_model(std::string_view name, F&& fn) {
  return std::apply(
      [&](auto... m) {
        return ((m.Name == name ? (static_cast<void>(fn(m)), true) : false) || ...);
      },
      AllModels{});
}

// The model of a problem in type-erased form, evaluated in double.
struct Model {
  std::string_view name, text, difficulty;
  int num_params = 0;
  int num_predictors = 1;
  bool log_response = false;                                     // residual log(y) - f (Nelson)
  double (*f)(const double* b, double x1, double x2) = nullptr;  // x2 unused for one predictor

  double operator()(const double* b, double x1, double x2 = 0.0) const { return f(b, x1, x2); }
};

namespace detail {

template <class M>
double evaluate(const double* b, double x1, [[maybe_unused]] double x2) {
  if constexpr (M::NumPredictors == 2) {
    return M::f(b, x1, x2);
  } else {
    return M::f(b, x1);
  }
}

template <class M>
constexpr Model describe() {
  return Model{M::Name,          M::Text,        M::Difficulty, M::NumParams,
               M::NumPredictors, M::LogResponse, &evaluate<M>};
}

inline constexpr auto registry = std::apply(
    [](auto... m) { return std::array<Model, sizeof...(m)>{describe<decltype(m)>()...}; },
    AllModels{});

}  // namespace detail

// The model of the problem `name` (exact, case-sensitive, e.g. "Misra1a"), or nullptr.
inline const Model* find_model(std::string_view name) {
  for (const Model& m : detail::registry) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

// The names of all 27 problems, in NIST's order.
inline std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const Model& m : detail::registry) names.emplace_back(m.name);
  return names;
}

// ---- residuals ---------------------------------------------------------------------------------

// Observation i's residual response - f(b) for the model type M; T is double or a Jet.
template <class M, class T>
T residual(const T* b, const Problem& p, Eigen::Index i) {
  const double r = M::LogResponse ? std::log(p.y[i]) : p.y[i];
  if constexpr (M::NumPredictors == 2) {
    return r - M::f(b, p.x[i], p.x2[i]);
  } else {
    return r - M::f(b, p.x[i]);
  }
}

// All residuals response - f(b) of p under m; throws std::invalid_argument when b, m and p do
// not fit together.
inline Eigen::VectorXd residuals(const Problem& p, const Model& m, const Eigen::VectorXd& b) {
  if (b.size() != m.num_params || p.num_params != m.num_params ||
      p.num_predictors != m.num_predictors) {
    throw std::invalid_argument(
        "liekit::nist::residuals: model " + std::string(m.name) + " has " +
        std::to_string(m.num_params) + " parameters and " + std::to_string(m.num_predictors) +
        " predictor(s); problem " + p.name + " has " + std::to_string(p.num_params) + " and " +
        std::to_string(p.num_predictors) + ", b has " + std::to_string(b.size()) + " entries");
  }
  Eigen::VectorXd r(p.num_observations());
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double response = m.log_response ? std::log(p.y[i]) : p.y[i];
    r[i] = response - m(b.data(), p.x[i], p.num_predictors == 2 ? p.x2[i] : 0.0);
  }
  return r;
}

// Residual sum of squares of p under m at b (what NIST certifies).
inline double rss(const Problem& p, const Model& m, const Eigen::VectorXd& b) {
  return residuals(p, m, b).squaredNorm();
}

// ---- scoring -----------------------------------------------------------------------------------

// NIST quotes every certified value (parameters, standard deviations, RSS) to 11 significant
// digits, so no more than 11 digits of agreement can be claimed.
inline constexpr double CertifiedDigits = 11.0;

// Log relative error: the number of leading digits in which value agrees with certified,
// -log10(|value - certified| / |certified|), or -log10|value| when certified is 0. Clamped to
// [0, digits]: 0 when off by more than 100% (or not finite), `digits` (default 11, the digits
// NIST certifies) at best.
inline double lre(double value, double certified, double digits = CertifiedDigits) {
  if (!std::isfinite(value)) return 0.0;
  const double error =
      certified == 0.0 ? std::abs(value) : std::abs(value - certified) / std::abs(certified);
  if (error == 0.0) return digits;
  return std::clamp(-std::log10(error), 0.0, digits);
}

// The smallest LRE over the entries (NIST's score for a parameter vector); 0 on a size mismatch.
inline double lre(const Eigen::VectorXd& values, const Eigen::VectorXd& certified,
                  double digits = CertifiedDigits) {
  if (values.size() != certified.size()) return 0.0;
  double worst = digits;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    worst = std::min(worst, lre(values[i], certified[i], digits));
  }
  return worst;
}

// ---- reading .dat files ------------------------------------------------------------------------

namespace detail {

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_blank(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_blank(s[i])) ++i;
    if (i > start) tokens.push_back(s.substr(start, i - start));
  }
  return tokens;
}

// Runs of blanks to one space, ends trimmed.
inline std::string collapse_blanks(std::string_view s) {
  std::string out;
  for (const std::string_view token : split(s)) {
    if (!out.empty()) out += ' ';
    out += token;
  }
  return out;
}

// An inclusive range of 1-based line numbers, and the header line that gave it.
struct LineRange {
  int first = 0, last = 0, declared_on = 0;
  int size() const { return last - first + 1; }
};

// The file as lines, and errors that name the file and a line.
class DatFile {
 public:
  explicit DatFile(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("liekit::nist::read_problem: " + path + ": cannot open file");
    std::string line;
    while (std::getline(in, line)) lines_.emplace_back(trim(line));  // drops CR, trailing blanks
    if (in.bad()) {
      throw std::runtime_error("liekit::nist::read_problem: " + path + ":" +
                               std::to_string(size() + 1) + ": read error");
    }
  }

  int size() const { return static_cast<int>(lines_.size()); }
  // Line n (1-based), trimmed; "" past the end.
  std::string_view line(int n) const {
    return n >= 1 && n <= size() ? std::string_view(lines_[n - 1]) : std::string_view();
  }

  // "<path>:<n>: ", the start of a message about line n.
  std::string at(int n) const { return path_ + ":" + std::to_string(n) + ": "; }

  [[noreturn]] void fail(int n, const std::string& what) const {
    throw std::runtime_error("liekit::nist::read_problem: " + at(n) + what);
  }

  double number(std::string_view token, int n) const {
    std::string_view digits = token;
    if (!digits.empty() && digits.front() == '+')
      digits.remove_prefix(1);  // from_chars takes no '+'
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty() ||
        !std::isfinite(value)) {
      fail(n, "'" + std::string(token) + "' is not a number");
    }
    return value;
  }

  int integer(std::string_view token, int n) const {
    int value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size() || token.empty()) {
      fail(n, "'" + std::string(token) + "' is not an integer");
    }
    return value;
  }

  // The one line in [first, last] that starts with `prefix`; fails unless there is exactly one.
  int find_prefixed(std::string_view prefix, int first, int last) const {
    int found = 0;
    for (int n = first; n <= last; ++n) {
      if (!line(n).starts_with(prefix)) continue;
      if (found != 0) fail(n, "second '" + std::string(prefix) + "' line");
      found = n;
    }
    if (found == 0) {
      fail(last, "no line starting with '" + std::string(prefix) + "' in lines " +
                     std::to_string(first) + " to " + std::to_string(last));
    }
    return found;
  }

  // The one line in [first, last] matching `pattern` (searched within the line), and its match.
  int find_matching(const std::regex& pattern, std::string_view what, int first, int last,
                    std::cmatch& match) const {
    int found = 0;
    for (int n = first; n <= last; ++n) {
      std::cmatch m;
      const std::string_view s = line(n);
      if (!std::regex_search(s.data(), s.data() + s.size(), m, pattern)) continue;
      if (found != 0) fail(n, "second " + std::string(what));
      found = n;
      match = m;
    }
    if (found == 0) {
      fail(last, "no " + std::string(what) + " in lines " + std::to_string(first) + " to " +
                     std::to_string(last));
    }
    return found;
  }

  // The header's "<label> (lines A to B)".
  LineRange range(std::string_view label, int header_last) const {
    const std::regex pattern(std::string(label) + R"(\s+\(lines\s+(\d+)\s+to\s+(\d+)\))");
    std::cmatch m;
    const int n =
        find_matching(pattern, "'" + std::string(label) + " (lines A to B)'", 1, header_last, m);
    LineRange r{integer(sv(m[1]), n), integer(sv(m[2]), n), n};
    if (r.first < 1 || r.last < r.first) {
      fail(n, std::string(label) + ": empty or invalid line range");
    }
    return r;
  }

  // The count in the line "<count> <word>..." of [first, last] (e.g. "3 Parameters (b1 to b3)"),
  // and that line.
  struct Count {
    int value = 0, line = 0;
  };
  Count count(std::string_view word, int first, int last) const {
    const std::regex pattern(R"(^(?:Data:\s*)?(\d+)\s+)" + std::string(word));
    std::cmatch m;
    const int n =
        find_matching(pattern, "'<count> " + std::string(word) + "' line", first, last, m);
    return {integer(sv(m[1]), n), n};
  }

  static std::string_view sv(const std::csub_match& m) {
    return std::string_view(m.first, static_cast<std::size_t>(m.length()));
  }

 private:
  std::string path_;
  std::vector<std::string> lines_;
};

// One unit of the last printed digit of a number token: 1e-9 for "2.8262414662E+01".
inline double last_digit_unit(std::string_view token) {
  const std::size_t e = token.find_first_of("eE");
  const std::string_view mantissa = token.substr(0, e);
  int exponent = 0;
  if (e != std::string_view::npos) {
    std::string_view digits = token.substr(e + 1);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    if (std::from_chars(digits.data(), digits.data() + digits.size(), exponent).ec != std::errc())
      exponent = 0;
  }
  const std::size_t dot = mantissa.find('.');
  const int decimals =
      dot == std::string_view::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  return std::pow(10.0, exponent - decimals);
}

// Whether the printed residual standard deviation sd is sqrt(RSS / dof) to the rounding of the
// two printed values: within half a unit of sd's last digit, plus what half a unit of the RSS's
// last digit moves the square root (relative change halved: sd * unit / (4 RSS)).
inline bool stddev_matches(double rss, std::string_view rss_token, double sd,
                           std::string_view sd_token, int dof) {
  if (dof < 1 || !(rss >= 0.0)) return false;
  const double computed = std::sqrt(rss / dof);
  const double rss_rounding = rss > 0.0 ? sd * last_digit_unit(rss_token) / (4.0 * rss) : 0.0;
  const double tolerance = 0.5 * last_digit_unit(sd_token) + rss_rounding + 4e-16 * sd;
  return std::abs(computed - sd) <= tolerance;
}

}  // namespace detail

// Reads a NIST StRD nonlinear-regression file in NIST's fixed layout: a header (lines 1-40)
// whose "File Format" entries give the line ranges of the starting values, the certified values
// and the data; then lines "bK = <Start 1> <Start 2> <certified> <std. dev.>"; the certified
// RSS, residual standard deviation, degrees of freedom and number of observations; then the
// data, columns "y x" (Nelson: "y x1 x2"). CRLF line ends and trailing blanks are accepted. The
// counts in the header, the parameter lines, the data lines and the certified summary must
// agree, with one exception: a "Degrees of Freedom" other than observations - parameters is
// accepted, as observations - parameters and with a warning in Problem::warnings naming the
// line, when the certified residual standard deviation is sqrt(RSS / (observations -
// parameters)) to its printed digits (NIST's Rat43.dat has such a misprint). Throws
// std::runtime_error "liekit::nist::read_problem: <path>:<line>: <what>" on a missing file, a
// malformed number, a wrong count or text out of place. The model's formula is read, not
// checked: model_for() checks it against the named problem's.
inline Problem read_problem(const std::string& path) {
  const detail::DatFile file(path);
  // The header is at most lines 1-40; a short file still gets its missing ranges reported.
  const int header_scan = std::min(file.size(), 40);
  const detail::LineRange starts = file.range("Starting Values", header_scan);
  const detail::LineRange certified = file.range("Certified Values", header_scan);
  const detail::LineRange data = file.range("Data", header_scan);
  const int header_last = starts.first - 1;
  if (certified.first != starts.first || certified.last < starts.last + 4) {
    file.fail(certified.declared_on,
              "the certified values must start with the starting values and hold the 4 "
              "summary lines after them");
  }
  if (data.first <= certified.last + 1 || starts.first <= 1) {
    file.fail(data.declared_on, "line ranges out of order");
  }
  if (file.size() < data.last) {
    file.fail(file.size() + 1, "unexpected end of file: the data run to line " +
                                   std::to_string(data.last) + " (line " +
                                   std::to_string(data.declared_on) + ")");
  }

  Problem p;
  p.path = path;

  // ---- header
  {
    const int n = file.find_prefixed("Dataset Name:", 1, header_last);
    const auto tokens =
        detail::split(file.line(n).substr(std::string_view("Dataset Name:").size()));
    if (tokens.empty()) file.fail(n, "no dataset name");
    p.name = tokens[0];
  }
  // The sections "Data:" (counts, difficulty) and "Model:" (parameter count, formula); only
  // there, so that the free text of the description cannot be mistaken for them.
  const int data_section = file.find_prefixed("Data:", 1, header_last);
  const int model = file.find_prefixed("Model:", 1, header_last);
  if (model < data_section) file.fail(model, "'Model:' before 'Data:'");
  {
    std::cmatch m;
    file.find_matching(std::regex(R"(\b(Lower|Average|Higher) Level of Difficulty)"),
                       "'<Lower|Average|Higher> Level of Difficulty' line", data_section, model - 1,
                       m);
    p.difficulty = m[1].str();
  }
  const auto header_predictors = file.count("Predictor", data_section, model - 1);
  const auto header_observations = file.count("Observation", data_section, model - 1);
  const auto header_params = file.count("Parameter", model, header_last);
  {
    // The model's formula: from its "y =" (or "log[y] =") line to the line ending in "+ e".
    const std::regex begins(R"(^(y|log\[y\])\s*=)"), ends(R"(\+\s*e$)");
    int first = 0;
    for (int n = model + 1; n <= header_last && first == 0; ++n) {
      const std::string_view s = file.line(n);
      if (std::regex_search(s.data(), s.data() + s.size(), begins)) first = n;
    }
    if (first == 0) file.fail(model, "no 'y = ...' formula after 'Model:'");
    std::string text;
    for (int n = first;; ++n) {
      if (n > header_last) file.fail(first, "the formula does not end in '+ e'");
      const std::string_view s = file.line(n);
      std::cmatch m;
      if (std::regex_search(s.data(), s.data() + s.size(), m, ends)) {
        text += ' ';
        text += s.substr(0, static_cast<std::size_t>(m.position(0)));
        break;
      }
      text += ' ';
      text += s;
    }
    p.model_text = detail::collapse_blanks(text);
    p.model_line = first;
  }

  // ---- parameters: "bK = <start>... <certified> <std. dev.>"
  p.num_params = starts.size();
  if (header_params.value != p.num_params) {
    file.fail(header_params.line, std::to_string(header_params.value) +
                                      " parameters, but the starting values are " +
                                      std::to_string(p.num_params) + " lines (line " +
                                      std::to_string(starts.declared_on) + ")");
  }
  p.certified_params.resize(p.num_params);
  p.certified_stddev.resize(p.num_params);
  for (int k = 0; k < p.num_params; ++k) {
    const int n = starts.first + k;
    const auto tokens = detail::split(file.line(n));
    const std::string label = "b" + std::to_string(k + 1);
    if (tokens.size() < 2 || tokens[0] != label || tokens[1] != "=") {
      file.fail(n, "expected '" + label + " = ...'");
    }
    if (tokens.size() < 5) {
      file.fail(n, "expected at least one starting value, the certified value and its std. dev.");
    }
    const std::size_t num_starts = tokens.size() - 4;
    if (k == 0) {
      p.starts.assign(num_starts, Eigen::VectorXd(p.num_params));
    } else if (num_starts != p.starts.size()) {
      file.fail(n, "expected " + std::to_string(p.starts.size()) + " starting values, as for b1");
    }
    for (std::size_t s = 0; s < num_starts; ++s) p.starts[s][k] = file.number(tokens[2 + s], n);
    p.certified_params[k] = file.number(tokens[tokens.size() - 2], n);
    p.certified_stddev[k] = file.number(tokens[tokens.size() - 1], n);
  }

  // ---- certified summary, after the parameters
  const auto summary = [&](std::string_view label, int& line) {
    line = file.find_prefixed(label, starts.last + 1, certified.last);
    const auto tokens = detail::split(file.line(line).substr(label.size()));
    if (tokens.size() != 1)
      file.fail(line, "expected one value after '" + std::string(label) + "'");
    return tokens[0];
  };
  int rss_line = 0, sd_line = 0, dof_line = 0, obs_line = 0;
  const std::string_view rss_token = summary("Residual Sum of Squares:", rss_line);
  const std::string_view sd_token = summary("Residual Standard Deviation:", sd_line);
  p.certified_rss = file.number(rss_token, rss_line);
  p.certified_residual_stddev = file.number(sd_token, sd_line);
  p.degrees_of_freedom = file.integer(summary("Degrees of Freedom:", dof_line), dof_line);
  const int num_observations = file.integer(summary("Number of Observations:", obs_line), obs_line);
  if (num_observations != data.size()) {
    file.fail(obs_line, std::to_string(num_observations) + " observations, but the data are " +
                            std::to_string(data.size()) + " lines (" + std::to_string(data.first) +
                            " to " + std::to_string(data.last) + ")");
  }
  if (header_observations.value != num_observations) {
    file.fail(header_observations.line, std::to_string(header_observations.value) +
                                            " observations, but line " + std::to_string(obs_line) +
                                            " says " + std::to_string(num_observations));
  }
  const int dof = num_observations - p.num_params;
  if (p.degrees_of_freedom != dof) {
    // NIST's own Rat43.dat prints 9 for 15 - 4 = 11, and its residual standard deviation is
    // sqrt(RSS / 11): a misprint, which the certified values themselves settle.
    const std::string mismatch = std::to_string(p.degrees_of_freedom) +
                                 " degrees of freedom, but observations - " +
                                 "parameters = " + std::to_string(num_observations) + " - " +
                                 std::to_string(p.num_params) + " = " + std::to_string(dof);
    const std::string sd = "the residual standard deviation (line " + std::to_string(sd_line) + ")",
                      root = "sqrt(RSS / " + std::to_string(dof) + ")";
    if (!detail::stddev_matches(p.certified_rss, rss_token, p.certified_residual_stddev, sd_token,
                                dof)) {
      file.fail(dof_line, mismatch + ", and " + sd + " is not " + root + " either");
    }
    p.warnings.push_back(file.at(dof_line) + mismatch + "; " + sd + " is " + root +
                         " to its printed digits, so " + std::to_string(dof) + " is used");
    p.degrees_of_freedom = dof;
  }

  // ---- data: the column header "Data: y x..." just above, then one observation a line
  {
    const int n = data.first - 1;
    const auto columns = detail::split(file.line(n));
    if (columns.size() < 3 || columns[0] != "Data:" || columns[1] != "y") {
      file.fail(n, "expected the column header 'Data: y x...'");
    }
    p.num_predictors = static_cast<int>(columns.size()) - 2;
    if (p.num_predictors != header_predictors.value || p.num_predictors > 2) {
      file.fail(n, std::to_string(p.num_predictors) + " predictor columns, but line " +
                       std::to_string(header_predictors.line) + " says " +
                       std::to_string(header_predictors.value) + " (and at most 2 are supported)");
    }
  }
  p.y.resize(num_observations);
  p.x.resize(num_observations);
  p.x2.resize(p.num_predictors == 2 ? num_observations : 0);
  for (int i = 0; i < num_observations; ++i) {
    const int n = data.first + i;
    const auto tokens = detail::split(file.line(n));
    if (static_cast<int>(tokens.size()) != 1 + p.num_predictors) {
      file.fail(n, "expected " + std::to_string(1 + p.num_predictors) + " numbers, found " +
                       std::to_string(tokens.size()));
    }
    p.y[i] = file.number(tokens[0], n);
    p.x[i] = file.number(tokens[1], n);
    if (p.num_predictors == 2) p.x2[i] = file.number(tokens[2], n);
  }
  for (int n = data.last + 1; n <= file.size(); ++n) {
    if (!file.line(n).empty()) {
      file.fail(n, "text after the data, which end at line " + std::to_string(data.last));
    }
  }
  return p;
}

namespace detail {

// s without its blanks: formulas compare regardless of spacing and line breaks.
inline std::string without_blanks(std::string_view s) {
  std::string out;
  for (const char c : s)
    if (!is_blank(c)) out += c;
  return out;
}

}  // namespace detail

// The model of the problem p read from a file: its dataset name picks the model, and the formula
// of the file's "Model:" section must be that model's (blanks aside), so that a file whose name
// and formula disagree is not solved under the wrong model. Throws std::runtime_error
// "liekit::nist::model_for: <path>:<line>: ..." naming both formulas, or the unknown name.
inline const Model& model_for(const Problem& p) {
  const std::string where = "liekit::nist::model_for: " + p.path + ":";
  const Model* m = find_model(p.name);
  if (m == nullptr) throw std::runtime_error(where + " unknown problem '" + p.name + "'");
  if (detail::without_blanks(p.model_text) != detail::without_blanks(m->text)) {
    throw std::runtime_error(where + std::to_string(p.model_line) + ": the file's model is '" +
                             p.model_text + "', but the model of " + p.name + " is '" +
                             std::string(m->text) + "'");
  }
  return *m;
}

}  // namespace liekit::nist
