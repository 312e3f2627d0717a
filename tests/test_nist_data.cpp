// benchmarks/nist/nist.hpp: every NIST StRD file in <LIEKIT_SHARED_DATA_DIR>/nist parses, is a
// known problem whose model has the file's parameter count and formula, and reproduces the
// certified residual sum of squares at the certified parameters; the reader's errors name the
// file and line; a file's formula must be its named model's (model_for); a misprinted "Degrees of
// Freedom" is read as n - p with a warning when the certified values settle it, and is an error
// when they do not; the registry; LRE; and the models over ceres::Jet (values as in double,
// derivatives as central differences). Tests that need the data skip when it is absent, one test
// case per problem, so the 8 held-out higher-difficulty files are tested once they are added.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "nist/nist.hpp"
#include "test_throws.hpp"

namespace test_nist_data {

using liekit_test::ThrowsNaming;

namespace fs = std::filesystem;
namespace nist = liekit::nist;

fs::path nist_dir() {
  return fs::path(LIEKIT_SHARED_DATA_DIR) / "nist";
}

std::vector<fs::path> dat_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(nist_dir())) {
    if (entry.is_regular_file() && entry.path().extension() == ".dat")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

// ---- Jets ---------------------------------------------------------------------------------------

// df_i/db_j of model M over all observations of p, by forward-mode ceres::Jet; also checks that
// the Jet values equal the double residuals.
template <class M>
Eigen::MatrixXd jet_jacobian(const nist::Problem& p, const Eigen::VectorXd& b) {
  constexpr int N = M::NumParams;
  using Jet = ceres::Jet<double, N>;
  std::array<Jet, N> bj;
  for (int j = 0; j < N; ++j) bj[j] = Jet(b[j], j);
  Eigen::MatrixXd J(p.num_observations(), N);
  for (Eigen::Index i = 0; i < J.rows(); ++i) {
    const Jet r = nist::residual<M>(bj.data(), p, i);
    const double r_double = nist::residual<M>(b.data(), p, i);
    // Jet divides as f * (1/g), so the values may differ in the last bits.
    EXPECT_NEAR(r.a, r_double, 1e-13 * (1.0 + std::abs(p.y[i]))) << "observation " << i;
    J.row(i) = -r.v.transpose();  // residual = response - f
  }
  return J;
}

// Central differences of model M in double, steps relative to |b_j|.
template <class M>
Eigen::MatrixXd central_difference_jacobian(const nist::Problem& p, const Eigen::VectorXd& b) {
  Eigen::MatrixXd J(p.num_observations(), M::NumParams);
  for (int j = 0; j < M::NumParams; ++j) {
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * std::abs(b[j]);
    Eigen::VectorXd plus = b, minus = b;
    plus[j] += h;
    minus[j] -= h;
    for (Eigen::Index i = 0; i < J.rows(); ++i) {
      // f = response - residual; the response cancels.
      J(i, j) = (nist::residual<M>(minus.data(), p, i) - nist::residual<M>(plus.data(), p, i)) /
                (plus[j] - minus[j]);
    }
  }
  return J;
}

// ---- per problem: parse, known model, counts, formula, certified RSS ---------------------------

class NistProblem : public testing::TestWithParam<std::string> {};

TEST_P(NistProblem, CertifiedParametersReproduceCertifiedRss) {
  const fs::path path = nist_dir() / (GetParam() + ".dat");
  if (!fs::exists(path)) GTEST_SKIP() << path << " not present (the folder holds 19 of 27)";

  const nist::Problem p = nist::read_problem(path.string());
  const nist::Model* model = nist::find_model(p.name);
  ASSERT_NE(model, nullptr) << p.name;
  EXPECT_EQ(p.name, GetParam());
  EXPECT_EQ(p.model_text, model->text);
  EXPECT_EQ(p.difficulty, model->difficulty);
  EXPECT_EQ(p.num_params, model->num_params);
  EXPECT_EQ(p.num_predictors, model->num_predictors);
  ASSERT_EQ(p.starts.size(), 2u);  // Start 1 and Start 2
  for (const Eigen::VectorXd& start : p.starts) EXPECT_EQ(start.size(), p.num_params);
  ASSERT_EQ(p.certified_params.size(), p.num_params);
  ASSERT_EQ(p.certified_stddev.size(), p.num_params);
  EXPECT_EQ(p.x.size(), p.num_observations());
  EXPECT_EQ(p.x2.size(), p.num_predictors == 2 ? p.num_observations() : 0);
  EXPECT_EQ(p.degrees_of_freedom, p.num_observations() - p.num_params);

  const double rss = nist::rss(p, *model, p.certified_params);
  if (p.name != "Lanczos1") {
    EXPECT_LE(std::abs(rss - p.certified_rss), 1e-9 * p.certified_rss)
        << "rss " << rss << ", certified " << p.certified_rss;
  }

  ASSERT_TRUE(nist::visit_model(p.name, [&](auto m) {
    using M = decltype(m);
    const Eigen::MatrixXd J = jet_jacobian<M>(p, p.certified_params);
    const Eigen::MatrixXd D = central_difference_jacobian<M>(p, p.certified_params);
    for (int j = 0; j < M::NumParams; ++j) {
      const double scale = J.col(j).cwiseAbs().maxCoeff();
      EXPECT_LE((J.col(j) - D.col(j)).cwiseAbs().maxCoeff(), 1e-6 * scale) << "d/db" << j + 1;
    }

    if (p.name == "Lanczos1") {
      // README caveat: Lanczos1's data are its model to 14 digits, and its certified RSS
      // (1.4e-25) is below what double evaluation at the 11-digit certified parameters can give
      // (about 4e-21), so a relative tolerance cannot hold. Bound instead what rounding b to 11
      // significant digits (half a unit in the 11th digit, h_j) and evaluation in double (a few
      // eps of |y|) can add to each residual: to first order |r_i| <= |r*_i| + d_i with
      // d_i = sum_j |df_i/db_j| h_j + 8 eps |y_i|, so sqrt(RSS) <= sqrt(certified RSS) + |d|
      // (triangle inequality). Measured: RSS 4.0e-21, bound 1.4e-20.
      Eigen::VectorXd d = 8.0 * std::numeric_limits<double>::epsilon() * p.y.cwiseAbs();
      for (int j = 0; j < M::NumParams; ++j) {
        const double b = p.certified_params[j];
        const double h = 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(b))) - 10.0);
        d += J.col(j).cwiseAbs() * h;
      }
      const double bound = std::pow(std::sqrt(p.certified_rss) + d.norm(), 2);
      EXPECT_LE(rss, bound);
      // The bound still tells models apart: far below Lanczos2's certified 2.2e-11, the RSS
      // of data rounded to 6 digits.
      EXPECT_LT(bound, 1e-18);
    }
  }));
}

INSTANTIATE_TEST_SUITE_P(All, NistProblem, testing::ValuesIn(nist::model_names()),
                         [](const testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// Every .dat file present is one of the 27 problems, under its own name.
TEST(NistData, EveryFileIsAKnownProblem) {
  if (!fs::is_directory(nist_dir())) GTEST_SKIP() << nist_dir() << " not present";
  const std::vector<fs::path> files = dat_files();
  if (files.empty()) GTEST_SKIP() << "no .dat files in " << nist_dir();
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    nist::Problem p;
    ASSERT_NO_THROW(p = nist::read_problem(path.string()));
    EXPECT_EQ(p.name, path.stem().string());
    const nist::Model* model = nist::find_model(p.name);
    ASSERT_NE(model, nullptr);
    EXPECT_EQ(model->num_params, p.num_params);
    EXPECT_NO_THROW(EXPECT_EQ(&nist::model_for(p), model));  // the file's formula is its model's
    EXPECT_TRUE(p.warnings.empty());
  }
}

// ---- the reader on a small file in NIST's layout, and its errors -------------------------------

// A 64-line Misra1a-like file: two parameters, four observations. lines[n - 1] is line n.
std::vector<std::string> synthetic_lines() {
  std::vector<std::string> lines(64, "");
  const auto set = [&](int n, std::string text) { lines[n - 1] = std::move(text); };
  set(1, "NIST/ITL StRD");
  set(2, "Dataset Name:  Misra1a           (Misra1a.dat)");
  set(4, "File Format:   ASCII");
  set(5, "               Starting Values   (lines 41 to 42)");
  set(6, "               Certified Values  (lines 41 to 47)");
  set(7, "               Data              (lines 61 to 64)");
  set(9, "Procedure:     Nonlinear Least Squares Regression");
  set(11, "Description:   A made-up file with 2 Parameters in the text to be ignored.");
  set(25, "Data:          1 Response Variable  (y = volume)");
  set(26, "               1 Predictor Variable (x = pressure)");
  set(27, "               4 Observations");
  set(28, "               Lower Level of Difficulty");
  set(29, "               Observed Data");
  set(31, "Model:         Exponential Class");
  set(32, "               2 Parameters (b1 and b2)");
  set(34, "               y = b1*(1-exp[-b2*x])  +  e");
  set(38, "          Starting values                  Certified Values");
  set(40, "        Start 1     Start 2           Parameter     Standard Deviation");
  set(41, "  b1 =   500         250           2.3894212918E+02  2.7070075241E+00");
  set(42, "  b2 =     0.0001      0.0005      5.5015643181E-04  7.2668688436E-06");
  set(44, "Residual Sum of Squares:                    1.2455138894E-01");
  set(45, "Residual Standard Deviation:                1.0187876330E-01");
  set(46, "Degrees of Freedom:                                2");
  set(47, "Number of Observations:                            4");
  set(60, "Data:   y               x");
  set(61, "      10.07E0      77.6E0");
  set(62, "      14.73E0     114.9E0");
  set(63, "      17.94E0     141.1E0");
  set(64, "      23.93E0     190.8E0");
  return lines;
}

// Rat43's layout and certified values as NIST ships them, misprint included: "Degrees of
// Freedom: 9" (line 48) for 15 observations and 4 parameters, where the residual standard
// deviation 2.8262414662E+01 is sqrt(RSS / 11) (sqrt(RSS / 9) would be 3.1245275035E+01). The
// data lines are the model at the certified values, not NIST's data: the reader does not fit them.
std::vector<std::string> rat43_lines() {
  std::vector<std::string> lines(75, "");
  const auto set = [&](int n, std::string text) { lines[n - 1] = std::move(text); };
  set(1, "NIST/ITL StRD");
  set(2, "Dataset Name:  Rat43             (Rat43.dat)");
  set(4, "File Format:   ASCII");
  set(5, "               Starting Values   (lines 41 to 44)");
  set(6, "               Certified Values  (lines 41 to 49)");
  set(7, "               Data              (lines 61 to 75)");
  set(30, "Data:          1 Response  (y = onion bulb dry weight)");
  set(31, "               1 Predictor (x = growing time)");
  set(32, "               15 Observations");
  set(33, "               Higher Level of Difficulty");
  set(34, "               Observed Data");
  set(36, "Model:         Exponential Class");
  set(37, "               4 Parameters (b1 to b4)");
  set(39, "               y = b1 / ((1+exp[b2-b3*x])**(1/b4))  +  e");
  set(41, "  b1 =   100         700           6.9964151270E+02  1.6302297817E+01");
  set(42, "  b2 =    10           5           5.2771253025E+00  2.0828735829E+00");
  set(43, "  b3 =     1           0.75        7.5962938329E-01  1.9566123451E-01");
  set(44, "  b4 =     1           1.3         1.2792483859E+00  6.8761936385E-01");
  set(46, "Residual Sum of Squares:                    8.7864049080E+03");
  set(47, "Residual Standard Deviation:                2.8262414662E+01");
  set(48, "Degrees of Freedom:                                9");
  set(49, "Number of Observations:                           15");
  set(60, "Data:   y          x");
  const double b[4] = {6.9964151270E+02, 5.2771253025E+00, 7.5962938329E-01, 1.2792483859E+00};
  for (int i = 1; i <= 15; ++i) {
    set(60 + i, "  " + std::to_string(nist::models::Rat43::f(b, i)) + "  " + std::to_string(i));
  }
  return lines;
}

// Writes lines with CRLF ends and trailing blanks, as NIST's files have them.
fs::path write_file(const std::string& name, const std::vector<std::string>& lines) {
  const fs::path path = fs::path(testing::TempDir()) / name;
  std::ofstream out(path, std::ios::binary);
  for (const std::string& line : lines) out << line << "  \r\n";
  return path;
}

// read_problem's error message on these lines ("" if it did not throw).
std::string read_error(const std::vector<std::string>& lines) {
  const fs::path path = write_file("liekit_nist_bad.dat", lines);
  std::string message;
  try {
    nist::read_problem(path.string());
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  fs::remove(path);
  return message;
}

// In every file the residual standard deviation is sqrt(RSS / (n - p)) to its printed digits, so
// a misprinted "Degrees of Freedom" (NIST's Rat43.dat has one; it is not in the folder) would be
// read as n - p, with a warning naming the line: the reader's tolerance fits NIST's rounding.
TEST(NistData, AMisprintedDegreesOfFreedomIsReadAsObservationsMinusParameters) {
  if (!fs::is_directory(nist_dir())) GTEST_SKIP() << nist_dir() << " not present";
  const std::vector<fs::path> files = dat_files();
  if (files.empty()) GTEST_SKIP() << "no .dat files in " << nist_dir();
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    std::ifstream in(path, std::ios::binary);
    std::vector<std::string> lines;
    int dof_line = 0;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
      if (line.starts_with("Degrees of Freedom:")) dof_line = static_cast<int>(lines.size());
    }
    ASSERT_GT(dof_line, 0);
    const nist::Problem original = nist::read_problem(path.string());
    const int dof = original.degrees_of_freedom;
    lines[dof_line - 1] = "Degrees of Freedom:  " + std::to_string(dof + 2);
    const fs::path copy = write_file("liekit_nist_dof.dat", lines);
    nist::Problem p;
    ASSERT_NO_THROW(p = nist::read_problem(copy.string()));
    fs::remove(copy);
    EXPECT_EQ(p.degrees_of_freedom, dof);
    ASSERT_EQ(p.warnings.size(), 1u);
    EXPECT_TRUE(contains(p.warnings[0], "liekit_nist_dof.dat:" + std::to_string(dof_line) + ":"))
        << p.warnings[0];
  }
}

TEST(NistReader, ReadsNistLayout) {
  const fs::path path = write_file("liekit_nist_good.dat", synthetic_lines());
  const nist::Problem p = nist::read_problem(path.string());
  fs::remove(path);
  EXPECT_EQ(p.name, "Misra1a");
  EXPECT_EQ(p.model_text, "y = b1*(1-exp[-b2*x])");
  EXPECT_EQ(p.difficulty, "Lower");
  EXPECT_EQ(p.num_params, 2);
  EXPECT_EQ(p.num_predictors, 1);
  ASSERT_EQ(p.starts.size(), 2u);
  EXPECT_EQ(p.starts[0], Eigen::Vector2d(500, 0.0001));
  EXPECT_EQ(p.starts[1], Eigen::Vector2d(250, 0.0005));
  EXPECT_EQ(p.certified_params, Eigen::Vector2d(2.3894212918E+02, 5.5015643181E-04));
  EXPECT_EQ(p.certified_stddev, Eigen::Vector2d(2.7070075241E+00, 7.2668688436E-06));
  EXPECT_EQ(p.certified_rss, 1.2455138894E-01);
  EXPECT_EQ(p.certified_residual_stddev, 1.0187876330E-01);
  EXPECT_EQ(p.degrees_of_freedom, 2);
  EXPECT_EQ(p.y, Eigen::Vector4d(10.07, 14.73, 17.94, 23.93));
  EXPECT_EQ(p.x, Eigen::Vector4d(77.6, 114.9, 141.1, 190.8));
  EXPECT_EQ(p.x2.size(), 0);
  EXPECT_EQ(p.path, path.string());
  EXPECT_EQ(p.model_line, 34);
  EXPECT_TRUE(p.warnings.empty());

  const nist::Model& model = *nist::find_model(p.name);
  const Eigen::VectorXd r = nist::residuals(p, model, p.certified_params);
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double b1 = p.certified_params[0], b2 = p.certified_params[1];
    EXPECT_DOUBLE_EQ(r[i], p.y[i] - b1 * (1.0 - std::exp(-b2 * p.x[i])));
  }
  EXPECT_DOUBLE_EQ(nist::rss(p, model, p.certified_params), r.squaredNorm());
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { nist::rss(p, model, Eigen::Vector3d::Ones()); },
      {"nist::residuals", "has 2 parameters", "b has 3 entries"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { nist::rss(p, *nist::find_model("Chwirut1"), Eigen::Vector3d::Ones()); },
      {"nist::residuals", "model Chwirut1 has 3 parameters"}));
}

TEST(NistReader, ErrorsNameFileAndLine) {
  struct Case {
    int line;          // the line to replace (1-based)
    std::string text;  // its new text
    std::string where, what;
  };
  const std::vector<Case> cases = {
      {63, "      17.94E0     141.1Q0", "liekit_nist_bad.dat:63:", "'141.1Q0' is not a number"},
      {62, "      14.73E0", "liekit_nist_bad.dat:62:", "expected 2 numbers, found 1"},
      {42, "  b2 =     0.0001      0.0005      5.5O15643181E-04  7.2668688436E-06",
       "liekit_nist_bad.dat:42:", "is not a number"},
      {42, "  b3 =     0.0001      0.0005      5.5015643181E-04  7.2668688436E-06",
       "liekit_nist_bad.dat:42:", "expected 'b2 = ...'"},
      {47, "Number of Observations:                            5",
       "liekit_nist_bad.dat:47:", "5 observations, but the data are 4 lines"},
      {27, "               5 Observations", "liekit_nist_bad.dat:27:", "5 observations"},
      {32, "               3 Parameters (b1 to b3)", "liekit_nist_bad.dat:32:", "3 parameters"},
      {46, "Degrees of Freedom:                                3",
       "liekit_nist_bad.dat:46:", "degrees of freedom"},
      {34, "               y = b1*(1-exp[-b2*x])", "liekit_nist_bad.dat:34:", "'+ e'"},
      {7, "               Data              (lines 61 to 63)",
       "liekit_nist_bad.dat:47:", "4 observations, but the data are 3 lines"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> lines = synthetic_lines();
    lines[c.line - 1] = c.text;
    const std::string message = read_error(lines);
    EXPECT_TRUE(contains(message, c.where) && contains(message, c.what))
        << "line " << c.line << " = '" << c.text << "' gave: '" << message << "'";
  }

  // Truncated in the data: the first missing line.
  std::vector<std::string> truncated = synthetic_lines();
  truncated.pop_back();
  std::string message = read_error(truncated);
  EXPECT_TRUE(contains(message, "liekit_nist_bad.dat:64:") && contains(message, "end of file"))
      << message;

  // Text after the data.
  std::vector<std::string> longer = synthetic_lines();
  longer.push_back("");
  longer.push_back("      29.61E0     239.9E0");
  message = read_error(longer);
  EXPECT_TRUE(contains(message, "liekit_nist_bad.dat:66:") && contains(message, "after the data"))
      << message;

  const std::string missing = (fs::path(testing::TempDir()) / "liekit_nist_missing.dat").string();
  try {
    nist::read_problem(missing);
    ADD_FAILURE() << "no exception for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), missing) && contains(e.what(), "cannot open")) << e.what();
  }
}

// The dataset name picks the model, and the file's formula must be that model's: another
// problem's formula under Misra1a's name is an error naming both; spacing and line breaks in the
// formula do not matter; an unknown name is an error.
TEST(NistReader, TheFileFormulaMustBeTheNamedModel) {
  const auto model_error = [](const std::vector<std::string>& lines) {
    const fs::path path = write_file("liekit_nist_model.dat", lines);
    const nist::Problem p = nist::read_problem(path.string());
    fs::remove(path);
    std::string message;
    try {
      nist::model_for(p);
    } catch (const std::runtime_error& e) {
      message = e.what();
    }
    return message;
  };
  std::vector<std::string> lines = synthetic_lines();
  lines[34 - 1] = "               y = b1 * (1-(1+b2*x/2)**(-2))  +  e";  // Misra1b's
  const std::string message = model_error(lines);
  EXPECT_TRUE(contains(message, "liekit_nist_model.dat:34:") &&
              contains(message, "'y = b1 * (1-(1+b2*x/2)**(-2))'") &&
              contains(message, "'y = b1*(1-exp[-b2*x])'"))
      << message;

  lines = synthetic_lines();
  lines[34 - 1] = "               y = b1 * ( 1 -";
  lines[35 - 1] = "                   exp[-b2*x] )  +  e";
  EXPECT_EQ(model_error(lines), "");

  lines = synthetic_lines();
  lines[2 - 1] = "Dataset Name:  Misra9z           (Misra9z.dat)";
  EXPECT_TRUE(contains(model_error(lines), "unknown problem 'Misra9z'")) << model_error(lines);
}

// Rat43 as NIST ships it reads with its degrees of freedom as n - p = 11 and a warning naming
// line 48. A header that the certified values do not settle is still an error: the residual
// standard deviation of 9 degrees of freedom, or one unit off in its last digit (the tolerance
// is 0.58 units: half a unit for its own rounding, 0.08 for the RSS's through the square root;
// the file's value is 0.33 units from sqrt(RSS / 11)).
TEST(NistReader, MisprintedDegreesOfFreedomSettledByTheCertifiedValues) {
  const fs::path path = write_file("liekit_nist_rat43.dat", rat43_lines());
  const nist::Problem p = nist::read_problem(path.string());
  fs::remove(path);
  EXPECT_EQ(p.num_params, 4);
  EXPECT_EQ(p.num_observations(), 15);
  EXPECT_EQ(p.degrees_of_freedom, 11);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_TRUE(contains(p.warnings[0], "liekit_nist_rat43.dat:48:") &&
              contains(p.warnings[0], "9 degrees of freedom") &&
              contains(p.warnings[0], "sqrt(RSS / 11)"))
      << p.warnings[0];
  EXPECT_EQ(&nist::model_for(p), nist::find_model("Rat43"));

  for (const char* sd : {"3.1245275035E+01", "2.8262414663E+01", "2.8262414661E+01"}) {
    std::vector<std::string> lines = rat43_lines();
    lines[47 - 1] = std::string("Residual Standard Deviation:                ") + sd;
    const std::string message = read_error(lines);
    EXPECT_TRUE(contains(message, "liekit_nist_bad.dat:48:") &&
                contains(message, "9 degrees of freedom") &&
                contains(message, "is not sqrt(RSS / 11)"))
        << sd << " gave: '" << message << "'";
  }
}

// ---- registry ----------------------------------------------------------------------------------

TEST(NistModels, Registry) {
  EXPECT_EQ(nist::find_model("NoSuchProblem"), nullptr);
  EXPECT_EQ(nist::find_model("misra1a"), nullptr);  // names are case-sensitive
  EXPECT_EQ(nist::find_model(""), nullptr);
  bool called = false;
  EXPECT_FALSE(nist::visit_model("NoSuchProblem", [&](auto) { called = true; }));
  EXPECT_FALSE(called);

  const std::vector<std::string> names = nist::model_names();
  EXPECT_EQ(names.size(), 27u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (std::string_view held_out :
       {"Bennett5", "BoxBOD", "Eckerle4", "MGH09", "MGH10", "Rat42", "Rat43", "Thurber"}) {
    ASSERT_NE(nist::find_model(held_out), nullptr) << held_out;
    EXPECT_EQ(nist::find_model(held_out)->difficulty, "Higher");
  }
  for (const std::string& name : names) {
    const nist::Model* model = nist::find_model(name);
    ASSERT_NE(model, nullptr) << name;
    EXPECT_EQ(model->name, name);
    int num_params = 0;
    EXPECT_TRUE(nist::visit_model(name, [&](auto m) { num_params = decltype(m)::NumParams; }));
    EXPECT_EQ(model->num_params, num_params) << name;
  }
  EXPECT_EQ(nist::find_model("Nelson")->num_predictors, 2);
  EXPECT_TRUE(nist::find_model("Nelson")->log_response);
}

// The held-out models (no files here to check them against) at one point each, against their
// NIST formulas written out again here.
TEST(NistModels, HeldOutFormulas) {
  const auto check = [](const char* name, std::vector<double> b, double x, double expected) {
    const nist::Model* model = nist::find_model(name);
    ASSERT_NE(model, nullptr);
    ASSERT_EQ(static_cast<int>(b.size()), model->num_params) << name;
    EXPECT_NEAR((*model)(b.data(), x), expected, 1e-13 * std::abs(expected)) << name;
  };
  using std::exp, std::pow;
  check("Bennett5", {-1500, 45, 0.85}, 7.447168, -1500 * pow(45 + 7.447168, -1 / 0.85));
  check("BoxBOD", {100, 0.75}, 5, 100 * (1 - exp(-0.75 * 5)));
  check("Eckerle4", {1.5, 5, 450}, 445, 1.5 / 5 * exp(-0.5 * pow((445 - 450) / 5.0, 2)));
  check("MGH09", {0.25, 0.39, 0.415, 0.39}, 2, 0.25 * (4 + 2 * 0.39) / (4 + 2 * 0.415 + 0.39));
  check("MGH10", {0.02, 4000, 250}, 50, 0.02 * exp(4000 / (50 + 250.0)));
  check("Rat42", {100, 1, 0.1}, 9, 100 / (1 + exp(1 - 0.1 * 9)));
  check("Rat43", {700, 5, 0.75, 1.3}, 1, 700 / pow(1 + exp(5 - 0.75 * 1), 1 / 1.3));
  const double x = 0.5;
  check("Thurber", {1300, 1500, 500, 75, 1, 0.4, 0.05}, x,
        (1300 + 1500 * x + 500 * x * x + 75 * x * x * x) /
            (1 + 1 * x + 0.4 * x * x + 0.05 * x * x * x));
}

// ---- Jets without the data -------------------------------------------------------------------

TEST(NistModels, JetMatchesDouble) {
  // Roszman1 at its certified parameters, at x < b4 as in its data.
  const double b[4] = {2.0196866396E-01, -6.1953516256E-06, 1.2044556708E+03, -1.8134269537E+02};
  const double x = -2000.0;
  using Jet = ceres::Jet<double, 4>;
  const Jet bj[4] = {Jet(b[0], 0), Jet(b[1], 1), Jet(b[2], 2), Jet(b[3], 3)};
  const Jet f = nist::models::Roszman1::f(bj, x);
  const double f_double = nist::models::Roszman1::f(b, x);
  EXPECT_DOUBLE_EQ(f.a, f_double);
  EXPECT_DOUBLE_EQ(f_double, (*nist::find_model("Roszman1"))(b, x));

  // d/db: 1, -x, and through the principal arctan u = b3 / (x - b4).
  const double u = b[2] / (x - b[3]), pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(f.v[0], 1.0);
  EXPECT_DOUBLE_EQ(f.v[1], -x);
  EXPECT_NEAR(f.v[2], -1.0 / (pi * (1 + u * u) * (x - b[3])), 1e-15);
  EXPECT_NEAR(f.v[3], -u / (pi * (1 + u * u) * (x - b[3])), 1e-15);

  // NIST's arctan is not atan2(b3, x - b4): that is pi more here, one less in f.
  EXPECT_NEAR(f_double - (b[0] - b[1] * x - std::atan2(b[2], x - b[3]) / pi), 1.0, 1e-12);
}

TEST(NistScore, Lre) {
  EXPECT_EQ(nist::lre(1.2345678901, 1.2345678901), 11.0);  // capped at NIST's 11 digits
  EXPECT_EQ(nist::lre(2.0, 2.0, 6.0), 6.0);
  EXPECT_NEAR(nist::lre(1.000001, 1.0), 6.0, 1e-9);
  EXPECT_NEAR(nist::lre(-2.0002, -2.0), 4.0, 1e-9);
  EXPECT_EQ(nist::lre(3.0, 1.0), 0.0);  // off by 200%
  EXPECT_EQ(nist::lre(-1.0, 1.0), 0.0);
  EXPECT_EQ(nist::lre(std::numeric_limits<double>::quiet_NaN(), 1.0), 0.0);
  EXPECT_EQ(nist::lre(std::numeric_limits<double>::infinity(), 1.0), 0.0);
  EXPECT_NEAR(nist::lre(1e-5, 0.0), 5.0, 1e-9);  // certified 0: absolute
  EXPECT_EQ(nist::lre(0.0, 0.0), 11.0);
  EXPECT_NEAR(nist::lre(Eigen::Vector2d(1.0, 2.000002), Eigen::Vector2d(1.0, 2.0)), 6.0, 1e-9);
  EXPECT_EQ(nist::lre(Eigen::Vector2d(1.0, 2.0), Eigen::Vector3d(1.0, 2.0, 3.0)), 0.0);
}

}  // namespace test_nist_data
