// Reading and writing pose graphs in the g2o text format (SE2d and SE3d).
//
//   VERTEX_SE2 id x y theta
//   EDGE_SE2   i j dx dy dtheta I11 I12 I13 I22 I23 I33
//   VERTEX_SE3:QUAT id x y z qx qy qz qw
//   EDGE_SE3:QUAT   i j dx dy dz qx qy qz qw I11 I12 ... I16 I22 ... I66   (21 entries)
//   FIX id [id ...]
//
// Conventions.  Poses are world-from-body, X = (R, t); an edge measures Z_ij ~ X_i^-1 X_j.
// Quaternions are written qx qy qz qw (w last).  The information matrix Omega (inverse
// covariance, not its square root) is written as its upper triangle, row by row, in the order
// (translation, rotation): (x, y, theta) in 2D, (x, y, z, rx, ry, rz) in 3D, which is liekit's
// tangent order.  liekit reads the rotation block as information on the rotation vector of the
// residual r = log(Z_ij^-1 X_i^-1 X_j) (the reading of GTSAM's readG2o and of the Ceres
// examples), cost 0.5 r^T Omega r; see graph.hpp.  g2o's own 3D error uses the vector part of
// the quaternion of Z^-1 X_i^-1 X_j, about half the rotation vector, so the same file weighs
// rotations 4 times more here than in g2o's chi^2 (in 2D both read theta); the translation
// part of log (V^-1 t_E) and g2o's t_E also differ, at second order in the residual.
//
// Reading rules (each one has a test in tests/test_g2o.cpp):
//  - Blank lines and `#` comments (whole line or trailing) are skipped; fields are separated
//    by any run of spaces and tabs; CRLF line ends are accepted.
//  - A tag of the other dimension (EDGE_SE2 in a 3D read) or an unknown tag (VERTEX_XY,
//    PARAMS_SE3OFFSET, ...) is a G2oError naming the line and the tag.  With
//    G2oReadOptions::skip_unknown_tags such lines are skipped, with a warning per distinct tag
//    (never silently; see the last rule for its form).
//  - Wrong field count, a non-numeric token, a non-finite value, an id that is not a
//    non-negative integer: G2oError naming the line, the field (index from 1, the tag being
//    field 1, and name) and the token.  Numbers are read in the C locale (std::from_chars,
//    a leading '+' allowed; ids are plain decimal digits); subnormal values
//    (4.9e-324, 1e-310) are accepted as the values they are, values that overflow are
//    non-finite (an error), values below the subnormal range read as zero.
//  - A duplicate VERTEX id is an error; so is an edge with i == j, and an edge to an id
//    without a VERTEX line when the file has VERTEX lines.  A file with no VERTEX lines at all
//    has as poses all ids appearing in its edges, initialised by spanning_tree_initial, with a
//    warning saying so (and one more if the graph has more than one connected component).  A
//    VERTEX with no edge is kept, with a warning.  A file with no edges is an error.
//  - Poses are stored in increasing id order; graph.ids holds the file's ids, and is left empty
//    when they are exactly 0..n-1.  FIX lines give graph.fixed (sorted pose indices, each
//    once); FIX of an id that is not a pose is an error.
//  - Poses are kept as the file gives them, pose 0 (the lowest id) included: one away from the
//    origin is not moved there, nothing is re-anchored, no pose is fixed without a FIX line
//    (graph.fixed stays empty), and there is no warning.  The gauge is the solver's choice
//    (chordal_initial and benchmarks/posegraph keep pose 0, or the first fixed pose, where the
//    file has it).  Only without VERTEX lines does pose 0 start at the identity (above).
//  - Repeated edges (the same unordered pair of ids, in either direction) are all kept as
//    independent measurements, with a warning (a single repeat names its line and the first).
//  - Quaternions (vertices and edges) are normalised when | |q| - 1 | <=
//    quaternion_tolerance, else G2oError; a zero or non-finite one is always an error.
//  - The information matrix is made symmetric from its upper triangle and eigen-decomposed,
//    Omega = U diag(lambda) U^T.  If every eigenvalue is positive (> 0 and not subnormal) Omega
//    is used as read, however badly conditioned (parking-garage has eigenvalues near 1e-9: no
//    warning).  Otherwise (an indefinite or singular matrix, or one whose eigenvalues are all
//    subnormal) each eigenvalue below floor = max(eigenvalue_floor * lambda_max, DBL_MIN) is
//    raised to floor and Omega rebuilt from them, with a warning (a single repair names the
//    line, the smallest eigenvalue and the floor); lambda_max <= 0 (no positive direction at
//    all) is a G2oError.  Edge::information holds the matrix used, Edge::sqrt_information =
//    diag(lambda)^1/2 U^T, so that L^T L = Omega to rounding even for nearly singular Omega (no
//    Cholesky pivots).  A repaired edge keeps the file's matrix, symmetrized from its upper
//    triangle, in Edge::information_in_file: SE-Sync's weights read its blocks (sesync.hpp).
//  - Nothing half-read is returned: the reader builds everything locally and returns only a
//    complete result.  Errors are G2oError("<file>:<line>: <what was expected>, got '<token or
//    line>'"); errors about the whole file read "<file>: (whole file) ...".  Warnings read
//    "<file>:<line>: ..." ("<file>: (whole file) ..." when about the whole file), in line order.
//    A kind of warning that occurs on more than one line (repairs, repeated edges, vertices
//    without an edge, skipped lines of one tag) is one warning at its first line, with the count
//    and the first 5 lines: "<file>: 9021 information matrices repaired (...), lines 12, 13,
//    17, 20, 31, ...".
//
// Writing: values with 17 significant digits (max_digits10, so doubles read back exactly) in
// the C locale, quaternions with qw >= 0, the information as its upper triangle (Edge::
// information, so a repaired matrix is written repaired), one FIX line listing graph.fixed,
// vertex ids graph.id(index).  The path overload writes a temporary file next to the target and
// renames it over the target, so a failed write loses nothing.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <locale>
#include <map>
#include <optional>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "../se2.hpp"
#include "../se3.hpp"
#include "graph.hpp"
#include "spanning_tree.hpp"

namespace liekit::posegraph {

// A malformed or unreadable g2o file, or a failed write; the message names file and line.
class G2oError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct G2oReadOptions {
  bool skip_unknown_tags = false;      // skip unknown / other-dimension tags with a warning
  double quaternion_tolerance = 1e-3;  // accepted | |q| - 1 | before normalising
  double eigenvalue_floor = 1e-12;     // repair floor of an information matrix, times lambda_max
};

template <LieGroupType G>
struct G2oFile {
  Graph<G> graph;
  std::vector<std::string> warnings;  // "<file>:<line>: ...", in line order
};

namespace detail {

inline constexpr std::string_view kWholeFile = ": (whole file)";

// The fields of a line: comment and line end removed, split on spaces, tabs and CR.
inline std::vector<std::string_view> tokenize(std::string_view line) {
  if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  std::vector<std::string_view> tokens;
  constexpr std::string_view kSpace = " \t\r\v\f";
  std::size_t pos = line.find_first_not_of(kSpace);
  while (pos != std::string_view::npos) {
    const std::size_t end = line.find_first_of(kSpace, pos);
    tokens.push_back(line.substr(pos, end == std::string_view::npos ? end : end - pos));
    pos = end == std::string_view::npos ? end : line.find_first_not_of(kSpace, end);
  }
  return tokens;
}

inline std::string join(const std::vector<std::string_view>& tokens, std::size_t first,
                        std::size_t count) {
  std::string s;
  for (std::size_t k = first; k < first + count && k < tokens.size(); ++k) {
    if (!s.empty()) s += ' ';
    s += tokens[k];
  }
  return s;
}

template <class T>
std::string to_text(const T& value) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << value;
  return s.str();
}

// Where a message is about: "<file>:<line>: ".
inline std::string at(const std::string& file, int line) {
  return file + ":" + std::to_string(line) + ": ";
}

// One line being parsed: its tokens and what is needed to report on it.
struct LineContext {
  const std::string& file;
  int line;
  const std::vector<std::string_view>& tokens;
  const std::vector<std::string_view>* field_names;  // names of the fields, tag first

  [[noreturn]] void fail(const std::string& expected, std::string_view got) const {
    throw G2oError(at(file, line) + expected + ", got '" + std::string(got) + "'");
  }
  std::string field(std::size_t k) const {
    std::string s = "field " + std::to_string(k + 1);
    if (field_names && k < field_names->size()) s += " (" + std::string((*field_names)[k]) + ")";
    return s + " of " + std::string(tokens[0]);
  }

  // A finite double (C locale, subnormals accepted).
  double number(std::size_t k) const {
    std::string_view token = tokens[k];
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') digits.remove_prefix(1);
    double value = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc::invalid_argument || ptr != digits.data() + digits.size()) {
      fail("expected a number for " + field(k), token);
    }
    if (ec == std::errc::result_out_of_range) {
      // from_chars leaves value unset on overflow, on underflow below the subnormals and (for
      // some libraries) on subnormal results; strtod returns the nearest double (inf, a
      // subnormal or +-0) and only sets ERANGE, so its finite results are taken as they are.
      const std::string copy(digits);
      char* end = nullptr;
      value = std::strtod(copy.c_str(), &end);
      if (end != copy.c_str() + copy.size()) fail("expected a number for " + field(k), token);
    }
    if (!std::isfinite(value)) fail("expected a finite number for " + field(k), token);
    return value;
  }

  // A non-negative int written as decimal digits.
  int id(std::size_t k) const {
    const std::string_view token = tokens[k];
    int value = -1;
    const bool digits_only =
        !token.empty() && token.find_first_not_of("0123456789") == std::string_view::npos;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (!digits_only || ec != std::errc() || ptr != token.data() + token.size()) {
      fail("expected a non-negative integer id for " + field(k), token);
    }
    return value;
  }

  void expect_fields(std::size_t count, const std::string& layout) const {
    if (tokens.size() != count) {
      fail("expected " + std::to_string(count) + " fields (" + layout + "), got " +
               std::to_string(tokens.size()) + " in",
           join(tokens, 0, tokens.size()));
    }
  }
};

// Names "I11".."I66" of the upper triangle of an n x n matrix (n <= 9), row by row.
inline std::vector<std::string> upper_triangle_names(int n) {
  std::vector<std::string> names;
  for (int r = 0; r < n; ++r) {
    for (int c = r; c < n; ++c) {
      names.push_back({'I', static_cast<char>('1' + r), static_cast<char>('1' + c)});
    }
  }
  return names;
}

// What differs between the 2D and the 3D format.
template <class G>
struct Format;

template <>
struct Format<SE2d> {
  static constexpr int dimension = 2;
  static constexpr std::string_view vertex_tag = "VERTEX_SE2", edge_tag = "EDGE_SE2";
  static constexpr std::string_view other_vertex_tag = "VERTEX_SE3:QUAT",
                                    other_edge_tag = "EDGE_SE3:QUAT";
  static constexpr int pose_fields = 3;
  static constexpr std::array<std::string_view, 3> pose_names{"x", "y", "theta"};
  static constexpr std::array<std::string_view, 3> delta_names{"dx", "dy", "dtheta"};

  static SE2d pose(const LineContext&, const double* v, std::size_t, const G2oReadOptions&) {
    return SE2d::from_xy_theta(v[0], v[1], v[2]);
  }
  static void write(std::ostream& out, const SE2d& x) {
    out << x.translation()(0) << ' ' << x.translation()(1) << ' ' << x.angle();
  }
};

template <>
struct Format<SE3d> {
  static constexpr int dimension = 3;
  static constexpr std::string_view vertex_tag = "VERTEX_SE3:QUAT", edge_tag = "EDGE_SE3:QUAT";
  static constexpr std::string_view other_vertex_tag = "VERTEX_SE2", other_edge_tag = "EDGE_SE2";
  static constexpr int pose_fields = 7;
  static constexpr std::array<std::string_view, 7> pose_names{"x",  "y",  "z", "qx",
                                                              "qy", "qz", "qw"};
  static constexpr std::array<std::string_view, 7> delta_names{"dx", "dy", "dz", "qx",
                                                               "qy", "qz", "qw"};

  // v holds x y z qx qy qz qw read from tokens first.. first+6.
  static SE3d pose(const LineContext& ctx, const double* v, std::size_t first,
                   const G2oReadOptions& options) {
    const Eigen::Vector4d q(v[3], v[4], v[5], v[6]);
    const double norm = q.norm();
    const std::string got = join(ctx.tokens, first + 3, 4);
    if (!std::isfinite(norm) || !(norm > 0)) {
      ctx.fail("expected a non-zero quaternion (qx qy qz qw)", got);
    }
    if (!(std::abs(norm - 1) <= options.quaternion_tolerance)) {
      ctx.fail("expected a unit quaternion (qx qy qz qw) with | |q| - 1 | <= " +
                   to_text(options.quaternion_tolerance) + " (|q| = " + to_text(norm) + ")",
               got);
    }
    Eigen::Matrix<double, 7, 1> c;
    c << v[0], v[1], v[2], q / norm;
    return SE3d::from_coeffs_unchecked(c);
  }
  static void write(std::ostream& out, const SE3d& x) {
    Eigen::Vector4d q = x.coeffs().tail<4>();
    if (std::signbit(q(3))) q = -q;
    const auto t = x.translation();
    out << t(0) << ' ' << t(1) << ' ' << t(2) << ' ' << q(0) << ' ' << q(1) << ' ' << q(2) << ' '
        << q(3);
  }
};

template <class G>
std::vector<std::string_view> vertex_field_names() {
  std::vector<std::string_view> names{Format<G>::vertex_tag, "id"};
  for (const auto n : Format<G>::pose_names) names.push_back(n);
  return names;
}

// Information entry names, kept alive for the string_views of edge_field_names.
template <class G>
const std::vector<std::string>& information_names() {
  static const std::vector<std::string> names = upper_triangle_names(G::Dof);
  return names;
}

template <class G>
std::vector<std::string_view> edge_field_names() {
  std::vector<std::string_view> names{Format<G>::edge_tag, "i", "j"};
  for (const auto n : Format<G>::delta_names) names.push_back(n);
  for (const auto& n : information_names<G>()) names.push_back(n);
  return names;
}

inline std::uint64_t pair_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// (line, message) of the warnings of a read; line 0 is about the whole file.
using Warnings = std::vector<std::pair<int, std::string>>;

// One kind of warning that may occur on many lines: a single occurrence keeps its own message
// ("<file>:<line>: ..."), more become one "<file>: <count> <what>, lines a, b, ..." listing the
// first kListedLines, so a file with thousands of them reads in one line.
class RepeatedWarning {
 public:
  static constexpr std::size_t kListedLines = 5;

  explicit RepeatedWarning(std::string what) : what_(std::move(what)) {}

  // message() builds the occurrence's own message; it is called for the first one only.
  template <class Message>
  void add(int line, Message&& message) {
    if (count_++ == 0) first_message_ = std::forward<Message>(message)();
    if (lines_.size() < kListedLines) lines_.push_back(line);
  }

  void report(const std::string& file, Warnings& out) const {
    if (count_ == 0) return;
    if (count_ == 1) {
      out.emplace_back(lines_.front(), first_message_);
      return;
    }
    std::string s = file + ": " + std::to_string(count_) + " " + what_ + ", lines ";
    for (std::size_t k = 0; k < lines_.size(); ++k) {
      s += (k == 0 ? "" : ", ") + std::to_string(lines_[k]);
    }
    if (count_ > lines_.size()) s += ", ...";
    out.emplace_back(lines_.front(), std::move(s));
  }

 private:
  std::string what_;
  std::size_t count_ = 0;
  std::vector<int> lines_;  // the first kListedLines
  std::string first_message_;
};

// An edge's information as the reader keeps it (graph.hpp): the matrix used, its square root,
// and the file's own matrix when it had to be repaired.
template <class G>
struct ReadInformation {
  typename G::Jacobian information, sqrt_information;
  std::optional<typename G::Jacobian> in_file;
};

// Information matrix and its square root from the upper triangle, with the repair rule of the
// header comment; a repair is added to repairs.
template <class G>
ReadInformation<G> information_from_upper(const LineContext& ctx, const double* upper,
                                          const G2oReadOptions& options, RepeatedWarning& repairs) {
  using Matrix = typename G::Jacobian;
  constexpr int n = G::Dof;
  Matrix info;
  for (int r = 0, k = 0; r < n; ++r) {
    for (int c = r; c < n; ++c, ++k) info(r, c) = info(c, r) = upper[k];
  }
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(info);
  const auto got = [&ctx] {
    constexpr std::size_t count = n * (n + 1) / 2;
    return join(ctx.tokens, ctx.tokens.size() - count, count);
  };
  if (eig.info() != Eigen::Success) ctx.fail("expected a decomposable information matrix", got());
  const auto& lambda = eig.eigenvalues();  // increasing
  const Matrix& U = eig.eigenvectors();
  constexpr double kNormal = std::numeric_limits<double>::min();
  const double lambda_min = lambda(0), lambda_max = lambda(n - 1);
  if (lambda_min >= kNormal) {
    return {info, lambda.cwiseSqrt().asDiagonal() * U.transpose(), std::nullopt};
  }
  if (!(lambda_max > 0)) {
    ctx.fail("expected an information matrix with a positive direction (largest eigenvalue " +
                 to_text(lambda_max) + ")",
             got());
  }
  const double floor = std::max(options.eigenvalue_floor * lambda_max, kNormal);
  const Eigen::Matrix<double, n, 1> repaired = lambda.cwiseMax(floor);
  Matrix rebuilt = U * repaired.asDiagonal() * U.transpose();
  rebuilt = (0.5 * (rebuilt + rebuilt.transpose())).eval();
  repairs.add(ctx.line, [&] {
    return at(ctx.file, ctx.line) + "the information matrix is not positive definite " +
           "(smallest eigenvalue " + to_text(lambda_min) + ", largest " + to_text(lambda_max) +
           "): eigenvalues below " + to_text(floor) + " were raised to " + to_text(floor) +
           " = max(eigenvalue_floor * largest, DBL_MIN)";
  });
  return {rebuilt, repaired.cwiseSqrt().asDiagonal() * U.transpose(), info};
}

// What the lines of a file say, before the ids become pose indices.
template <class G>
struct G2oRecords {
  struct Vertex {
    int id;
    G pose;
    int line;
  };
  struct Edge {
    int id_i, id_j;
    G measurement;
    ReadInformation<G> information;
    int line;
  };
  std::vector<Vertex> vertices;
  std::vector<Edge> edges;
  std::vector<std::pair<int, int>> fix_ids;  // (id, line)
  Warnings warnings;
};

inline void check_read_options(const G2oReadOptions& options) {
  if (!(options.quaternion_tolerance >= 0) || !std::isfinite(options.quaternion_tolerance) ||
      !(options.eigenvalue_floor > 0) || !(options.eigenvalue_floor <= 1)) {
    std::ostringstream what;
    what << "read_g2o: need a finite quaternion_tolerance >= 0 and eigenvalue_floor in (0, 1], "
         << "got quaternion_tolerance = " << options.quaternion_tolerance
         << ", eigenvalue_floor = " << options.eigenvalue_floor;
    throw std::invalid_argument(what.str());
  }
}

// Reads the lines of one file, in order, into G2oRecords: everything a line tells by itself and
// with the lines before it (duplicate vertices, repeated edges) is checked here.
template <class G>
class RecordReader {
  using F = Format<G>;
  static constexpr std::size_t kPose = F::pose_fields;
  static constexpr std::size_t kInfo = G::Dof * (G::Dof + 1) / 2;

 public:
  RecordReader(const std::string& name, const G2oReadOptions& options)
      : name_(name),
        options_(options),
        vertex_names_(vertex_field_names<G>()),
        edge_names_(edge_field_names<G>()),
        vertex_layout_(join(vertex_names_, 0, vertex_names_.size())),
        edge_layout_(join(edge_names_, 0, edge_names_.size())) {}

  void read_line(int line, const std::vector<std::string_view>& tokens) {
    const std::string_view tag = tokens[0];
    if (tag == F::vertex_tag) {
      read_vertex(LineContext{name_, line, tokens, &vertex_names_});
    } else if (tag == F::edge_tag) {
      read_edge(LineContext{name_, line, tokens, &edge_names_});
    } else if (tag == "FIX") {
      read_fix(LineContext{name_, line, tokens, &fix_names_});
    } else {
      skip_unknown(line, tag);
    }
  }

  // The records, with the warnings of the lines read; G2oError for a file without edges.
  G2oRecords<G> finish() && {
    for (const auto& [tag, skipped] : skipped_) skipped.report(name_, records_.warnings);
    repairs_.report(name_, records_.warnings);
    repeats_.report(name_, records_.warnings);
    if (records_.edges.empty()) {
      throw G2oError(name_ + std::string(kWholeFile) + " expected at least one " +
                     std::string(F::edge_tag) + " line, got none");
    }
    return std::move(records_);
  }

 private:
  void read_vertex(const LineContext& ctx) {
    ctx.expect_fields(2 + kPose, vertex_layout_);
    const int id = ctx.id(1);
    for (std::size_t k = 0; k < kPose; ++k) values_[k] = ctx.number(2 + k);
    if (const auto it = vertex_line_.find(id); it != vertex_line_.end()) {
      ctx.fail("expected a new vertex id (" + std::to_string(id) + " has a VERTEX on line " +
                   std::to_string(it->second) + ")",
               ctx.tokens[1]);
    }
    vertex_line_.emplace(id, ctx.line);
    records_.vertices.push_back({id, F::pose(ctx, values_.data(), 2, options_), ctx.line});
  }

  void read_edge(const LineContext& ctx) {
    ctx.expect_fields(3 + kPose + kInfo, edge_layout_);
    const int id_i = ctx.id(1), id_j = ctx.id(2);
    if (id_i == id_j) {
      ctx.fail("expected an edge between two different poses", join(ctx.tokens, 1, 2));
    }
    for (std::size_t k = 0; k < kPose + kInfo; ++k) values_[k] = ctx.number(3 + k);
    const G z = F::pose(ctx, values_.data(), 3, options_);
    ReadInformation<G> information =
        information_from_upper<G>(ctx, values_.data() + kPose, options_, repairs_);
    warn_if_repeated(ctx, id_i, id_j);
    records_.edges.push_back({id_i, id_j, z, std::move(information), ctx.line});
  }

  // Repeated edges are kept as independent measurements, with a warning naming the first one.
  void warn_if_repeated(const LineContext& ctx, int id_i, int id_j) {
    const auto found = edge_line_.emplace(pair_key(id_i, id_j), ctx.line);
    if (found.second) return;
    const int first_line = found.first->second;
    repeats_.add(ctx.line, [&] {
      return at(name_, ctx.line) + std::string(F::edge_tag) + " " + std::to_string(id_i) + " " +
             std::to_string(id_j) + " repeats the edge between these poses of line " +
             std::to_string(first_line) + "; both are kept as independent measurements";
    });
  }

  void read_fix(const LineContext& ctx) {
    if (ctx.tokens.size() < 2) ctx.fail("expected at least one id after FIX", ctx.tokens[0]);
    for (std::size_t k = 1; k < ctx.tokens.size(); ++k) {
      records_.fix_ids.emplace_back(ctx.id(k), ctx.line);
    }
  }

  void skip_unknown(int line, std::string_view tag) {
    if (!options_.skip_unknown_tags) {
      const bool other = tag == F::other_vertex_tag || tag == F::other_edge_tag;
      throw G2oError(at(name_, line) + "expected a " + std::to_string(F::dimension) +
                     "D g2o tag (" + std::string(F::vertex_tag) + ", " + std::string(F::edge_tag) +
                     " or FIX), got '" + std::string(tag) + "'" +
                     (other ? " (a tag of the other dimension)"
                            : " (unknown; G2oReadOptions::skip_unknown_tags skips it)"));
    }
    const std::string key(tag);
    auto it = skipped_.find(key);
    if (it == skipped_.end()) {
      it = skipped_.emplace(key, RepeatedWarning("lines with tag '" + key + "' skipped")).first;
    }
    it->second.add(line, [&] { return at(name_, line) + "skipped 1 line with tag '" + key + "'"; });
  }

  const std::string& name_;
  const G2oReadOptions& options_;
  const std::vector<std::string_view> vertex_names_, edge_names_;
  const std::vector<std::string_view> fix_names_{"FIX"};
  const std::string vertex_layout_, edge_layout_;
  std::array<double, kPose + kInfo> values_{};
  std::unordered_map<int, int> vertex_line_;          // id -> line of its VERTEX
  std::unordered_map<std::uint64_t, int> edge_line_;  // unordered id pair -> first line
  std::map<std::string, RepeatedWarning> skipped_;    // one per tag
  RepeatedWarning repairs_{
      "information matrices repaired (not positive definite: eigenvalues raised to "
      "max(eigenvalue_floor * largest, DBL_MIN))"};
  RepeatedWarning repeats_{
      "edges repeat an earlier edge between the same poses (all kept as independent "
      "measurements)"};
  G2oRecords<G> records_;
};

template <class G>
G2oRecords<G> read_records(std::istream& in, const std::string& name,
                           const G2oReadOptions& options) {
  RecordReader<G> reader(name, options);
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::vector<std::string_view> tokens = tokenize(text);
    if (!tokens.empty()) reader.read_line(line, tokens);
  }
  if (in.bad()) throw G2oError(name + ": read error after line " + std::to_string(line));
  return std::move(reader).finish();
}

// The pose ids in increasing order: the VERTEX ids (the vertices are sorted by id with them),
// or the ids of the edges if the file has no VERTEX line.
template <class G>
std::vector<int> sort_pose_ids(G2oRecords<G>& records) {
  std::vector<int> ids;
  if (!records.vertices.empty()) {
    std::sort(records.vertices.begin(), records.vertices.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    for (const auto& v : records.vertices) ids.push_back(v.id);
    return ids;
  }
  for (const auto& e : records.edges) {
    ids.push_back(e.id_i);
    ids.push_back(e.id_j);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

inline std::unordered_map<int, int> index_of_ids(const std::vector<int>& ids) {
  std::unordered_map<int, int> index_of;
  index_of.reserve(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) index_of.emplace(ids[k], static_cast<int>(k));
  return index_of;
}

// graph.edges on pose indices; returns which poses an edge reads.  G2oError for an edge to an
// id without a VERTEX line.
template <class G>
std::vector<char> add_edges(const G2oRecords<G>& records,
                            const std::unordered_map<int, int>& index_of, const std::string& name,
                            Graph<G>& graph) {
  std::vector<char> has_edge(index_of.size(), 0);
  graph.edges.reserve(records.edges.size());
  for (const auto& e : records.edges) {
    const auto i = index_of.find(e.id_i), j = index_of.find(e.id_j);
    if (i == index_of.end() || j == index_of.end()) {
      const int missing = i == index_of.end() ? e.id_i : e.id_j;
      throw G2oError(at(name, e.line) + "expected an id with a " +
                     std::string(Format<G>::vertex_tag) + " line, got '" + std::to_string(missing) +
                     "'");
    }
    has_edge[static_cast<std::size_t>(i->second)] = 1;
    has_edge[static_cast<std::size_t>(j->second)] = 1;
    graph.edges.push_back({i->second, j->second, e.measurement, e.information.sqrt_information,
                           e.information.information, e.information.in_file});
  }
  return has_edge;
}

// graph.fixed: the sorted pose indices of the FIX lines, each once.
template <class G>
void add_fixed(const G2oRecords<G>& records, const std::unordered_map<int, int>& index_of,
               const std::string& name, Graph<G>& graph) {
  for (const auto& [id, fix_line] : records.fix_ids) {
    const auto it = index_of.find(id);
    if (it == index_of.end()) {
      throw G2oError(at(name, fix_line) + "expected the id of a pose after FIX, got '" +
                     std::to_string(id) + "'");
    }
    graph.fixed.push_back(it->second);
  }
  std::sort(graph.fixed.begin(), graph.fixed.end());
  graph.fixed.erase(std::unique(graph.fixed.begin(), graph.fixed.end()), graph.fixed.end());
}

// graph.initial from the VERTEX lines (a warning about the vertices without an edge), or, without
// them, along a spanning tree of the measurements (with a warning saying so).
template <class G>
void add_initial(G2oRecords<G>& records, const std::vector<char>& has_edge, int num_poses,
                 const std::string& name, Graph<G>& graph) {
  constexpr std::string_view tag = Format<G>::vertex_tag;
  if (!records.vertices.empty()) {
    RepeatedWarning unconstrained(std::string(tag) +
                                  " vertices have no edge (their poses are unconstrained)");
    graph.initial.reserve(records.vertices.size());
    for (std::size_t k = 0; k < records.vertices.size(); ++k) {
      const auto& v = records.vertices[k];
      graph.initial.push_back(v.pose);
      if (has_edge[k]) continue;
      unconstrained.add(v.line, [&] {
        return at(name, v.line) + std::string(tag) + " " + std::to_string(v.id) +
               " has no edge: its pose is unconstrained";
      });
    }
    unconstrained.report(name, records.warnings);
    return;
  }
  int components = 0;
  graph.initial = spanning_tree_initial<G>(num_poses, graph.edges, &components);
  const std::string whole = name + std::string(kWholeFile);
  records.warnings.emplace_back(0, whole + " no " + std::string(tag) +
                                       " lines: the poses are the " + std::to_string(num_poses) +
                                       " ids of the edges, initialised along a spanning tree of "
                                       "the measurements from the lowest id");
  if (components > 1) {
    records.warnings.emplace_back(0, whole + " the graph has " + std::to_string(components) +
                                         " connected components; each is initialised from the "
                                         "identity at its lowest id");
  }
}

inline bool is_identity_map(const std::vector<int>& ids) {
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] != static_cast<int>(k)) return false;
  }
  return true;
}

// The messages in line order (whole-file ones first), lines of equal number as they came.
inline std::vector<std::string> in_line_order(Warnings warnings) {
  std::stable_sort(warnings.begin(), warnings.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  out.reserve(warnings.size());
  for (auto& w : warnings) out.push_back(std::move(w.second));
  return out;
}

}  // namespace detail

// The dimension (2 or 3) of a g2o file, from its first VERTEX_/EDGE_ tag of SE2 or SE3:QUAT;
// G2oError if there is none or if tags of both dimensions appear.  Other tags are ignored.
inline int g2o_dimension(std::istream& in, const std::string& name) {
  using detail::at;
  std::string text;
  int line = 0, dimension = 0, first_line = 0;
  std::string first_tag;
  while (std::getline(in, text)) {
    ++line;
    const auto tokens = detail::tokenize(text);
    if (tokens.empty()) continue;
    int d = 0;
    if (tokens[0] == "VERTEX_SE2" || tokens[0] == "EDGE_SE2") d = 2;
    if (tokens[0] == "VERTEX_SE3:QUAT" || tokens[0] == "EDGE_SE3:QUAT") d = 3;
    if (d == 0) continue;
    if (dimension == 0) {
      dimension = d;
      first_line = line;
      first_tag = tokens[0];
    } else if (d != dimension) {
      throw G2oError(at(name, line) + "expected a " + std::to_string(dimension) + "D tag like '" +
                     first_tag + "' of line " + std::to_string(first_line) + ", got '" +
                     std::string(tokens[0]) + "'");
    }
  }
  if (in.bad()) throw G2oError(name + ": read error after line " + std::to_string(line));
  if (dimension == 0) {
    throw G2oError(name + std::string(detail::kWholeFile) +
                   " expected a VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT or EDGE_SE3:QUAT line, "
                   "got none");
  }
  return dimension;
}

inline int g2o_dimension(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw G2oError(path + ": cannot open the file for reading (" +
                   std::generic_category().message(errno) + ")");
  }
  return g2o_dimension(in, path);
}

// Reads a g2o pose graph of G = SE2d or SE3d from a stream; name is used in messages.
template <class G>
G2oFile<G> read_g2o(std::istream& in, const std::string& name, const G2oReadOptions& options = {}) {
  static_assert(std::same_as<G, SE2d> || std::same_as<G, SE3d>,
                "read_g2o reads SE2d (VERTEX_SE2, EDGE_SE2) or SE3d (VERTEX_SE3:QUAT, "
                "EDGE_SE3:QUAT) pose graphs");
  detail::check_read_options(options);
  detail::G2oRecords<G> records = detail::read_records<G>(in, name, options);
  std::vector<int> ids = detail::sort_pose_ids(records);
  const std::unordered_map<int, int> index_of = detail::index_of_ids(ids);

  G2oFile<G> result;
  Graph<G>& graph = result.graph;
  const std::vector<char> has_edge = detail::add_edges(records, index_of, name, graph);
  detail::add_fixed(records, index_of, name, graph);
  detail::add_initial(records, has_edge, static_cast<int>(ids.size()), name, graph);
  if (!detail::is_identity_map(ids)) graph.ids = std::move(ids);
  result.warnings = detail::in_line_order(std::move(records.warnings));
  return result;
}

// Reads a g2o file; G2oError names the file if it cannot be opened.
template <class G>
G2oFile<G> read_g2o(const std::string& path, const G2oReadOptions& options = {}) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw G2oError(path + ": cannot open the file for reading (" +
                   std::generic_category().message(errno) + ")");
  }
  return read_g2o<G>(in, path, options);
}

namespace detail {

// std::invalid_argument unless poses has one finite pose per pose of graph, and the graph's ids,
// edges and fixed poses are consistent with it.
template <class G>
void check_writable(const Graph<G>& graph, const std::vector<G>& poses) {
  const int n = graph.num_poses();
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("write_g2o: " + what);
  };
  if (static_cast<int>(poses.size()) != n) {
    fail("expected one pose per pose of the graph (" + std::to_string(n) + "), got " +
         std::to_string(poses.size()));
  }
  if (!graph.ids.empty()) {
    if (static_cast<int>(graph.ids.size()) != n)
      fail("graph.ids must be empty or hold one id per pose");
    std::vector<int> sorted = graph.ids;
    std::sort(sorted.begin(), sorted.end());
    if (sorted.front() < 0 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      fail("graph.ids must be distinct non-negative ids");
    }
  }
  for (const G& x : poses) {
    if (!x.coeffs().allFinite()) fail("a pose is not finite");
  }
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const Edge<G>& e = graph.edges[k];
    if (e.i < 0 || e.j < 0 || e.i >= n || e.j >= n) {
      fail("edge " + std::to_string(k) + " joins poses " + std::to_string(e.i) + " and " +
           std::to_string(e.j) + ", outside 0.." + std::to_string(n - 1));
    }
    if (!e.measurement.coeffs().allFinite() || !e.information.allFinite()) {
      fail("an edge measurement or information matrix is not finite");
    }
  }
  for (const int f : graph.fixed) {
    if (f < 0 || f >= n) fail("a fixed pose index is out of range");
  }
}

// The file's text: vertices, edges, then one FIX line, in the C locale with max_digits10.
template <class G>
std::string g2o_text(const Graph<G>& graph, const std::vector<G>& poses) {
  using F = Format<G>;
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (int k = 0; k < graph.num_poses(); ++k) {
    s << F::vertex_tag << ' ' << graph.id(k) << ' ';
    F::write(s, poses[static_cast<std::size_t>(k)]);
    s << '\n';
  }
  for (const Edge<G>& e : graph.edges) {
    s << F::edge_tag << ' ' << graph.id(e.i) << ' ' << graph.id(e.j) << ' ';
    F::write(s, e.measurement);
    for (int r = 0; r < G::Dof; ++r)
      for (int c = r; c < G::Dof; ++c) s << ' ' << e.information(r, c);
    s << '\n';
  }
  if (!graph.fixed.empty()) {
    s << "FIX";
    for (const int f : graph.fixed) s << ' ' << graph.id(f);
    s << '\n';
  }
  return std::move(s).str();
}

}  // namespace detail

// Writes graph with the given poses (one per pose of the graph, e.g. an optimised solution).
// std::invalid_argument for inconsistent input (checked before anything is written),
// std::runtime_error if the stream fails.
template <class G>
void write_g2o(std::ostream& out, const Graph<G>& graph, const std::vector<G>& poses) {
  static_assert(std::same_as<G, SE2d> || std::same_as<G, SE3d>,
                "write_g2o writes SE2d or SE3d pose graphs");
  detail::check_writable(graph, poses);
  const std::string text = detail::g2o_text(graph, poses);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw std::runtime_error("write_g2o: the output stream failed");
}

// Writes to path through a temporary file in the same folder, renamed over path once complete:
// on any failure path is left as it was.  G2oError names the file.
template <class G>
void write_g2o(const std::string& path, const Graph<G>& graph, const std::vector<G>& poses) {
  std::ostringstream content;
  write_g2o(content, graph, poses);  // checks the input before a file is touched
  const std::string text = std::move(content).str();

  std::random_device random;
  std::ostringstream suffix;
  suffix << ".tmp." << std::hex << random() << random();
  const std::string temporary = path + suffix.str();
  std::error_code ec;
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw G2oError(path + ": cannot create the temporary file '" + temporary + "' (" +
                     std::generic_category().message(errno) + ")");
    }
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(temporary, ec);
      throw G2oError(path + ": writing the temporary file '" + temporary + "' failed");
    }
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(temporary, ec);
    throw G2oError(path + ": cannot replace the file with '" + temporary + "' (" + why + ")");
  }
}

}  // namespace liekit::posegraph
