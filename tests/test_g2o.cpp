// g2o pose-graph I/O (posegraph/g2o.hpp) and the spanning-tree initial guess
// (posegraph/spanning_tree.hpp): every documented reading rule on small in-memory files, write /
// read round trips, and the five benchmark files of the shared data folder when present.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "liekit/posegraph/g2o.hpp"
#include "liekit/posegraph/spanning_tree.hpp"
#include "liekit/se2.hpp"
#include "liekit/se3.hpp"
#include "test_throws.hpp"

namespace test_g2o {

using liekit_test::ThrowsNaming;

using liekit::SE2d;
using liekit::SE3d;
namespace pg = liekit::posegraph;

const std::string kName = "mem.g2o";

// Identity information, upper triangles.
const std::string kInfo2 = " 1 0 0 1 0 1";
const std::string kInfo3 = " 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";

std::string edge2(int i, int j, const std::string& info = kInfo2) {
  return "EDGE_SE2 " + std::to_string(i) + " " + std::to_string(j) + " 1 0 0" + info + "\n";
}
std::string edge3(int i, int j, const std::string& q = "0 0 0 1",
                  const std::string& info = kInfo3) {
  return "EDGE_SE3:QUAT " + std::to_string(i) + " " + std::to_string(j) + " 1 0 0 " + q + info +
         "\n";
}
std::string vertex2(int id) {
  return "VERTEX_SE2 " + std::to_string(id) + " 0 0 0\n";
}
std::string vertex3(int id) {
  return "VERTEX_SE3:QUAT " + std::to_string(id) + " 0 0 0 0 0 0 1\n";
}

template <class G>
pg::G2oFile<G> read(const std::string& text, const pg::G2oReadOptions& options = {}) {
  std::istringstream in(text);
  return pg::read_g2o<G>(in, kName, options);
}

// The message of the G2oError that reading text throws ("" and a test failure if none).
template <class G>
std::string error_of(const std::string& text, const pg::G2oReadOptions& options = {}) {
  try {
    read<G>(text, options);
  } catch (const pg::G2oError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no G2oError for:\n" << text;
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

void expect_all(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& p : parts)
    EXPECT_TRUE(contains(message, p)) << message << "\n  lacks: " << p;
}

template <class Matrix>
double relative_difference(const Matrix& a, const Matrix& b) {
  // max-abs norms: no squares, so subnormal-range matrices do not underflow
  return (a - b).cwiseAbs().maxCoeff() / std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
}

// ---- syntax: comments, blank lines, whitespace, CRLF ------------------------------------------

TEST(G2oSyntax, CommentsBlankLinesTabsAndCrlfReadLikeTheCleanFile) {
  const std::string clean =
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 2 0.5\nEDGE_SE2 0 1 1 2 0.5" + kInfo2 + "\n";
  const std::string messy =
      "# a header comment\r\n"
      "\r\n"
      "   \t \r\n"
      "VERTEX_SE2\t0  0 \t0 0   # trailing comment\r\n"
      "  VERTEX_SE2 1 1 2 0.5\r\n"
      "#VERTEX_SE2 7 0 0 0\r\n"
      "EDGE_SE2 0\t\t1 1 2 0.5 1 0 0 1 0 1#no space before it";  // no final newline
  const auto a = read<SE2d>(clean), b = read<SE2d>(messy);
  ASSERT_EQ(b.graph.num_poses(), 2);
  ASSERT_EQ(b.graph.edges.size(), 1u);
  EXPECT_TRUE(b.warnings.empty());
  for (int k = 0; k < 2; ++k) EXPECT_EQ(a.graph.initial[k].coeffs(), b.graph.initial[k].coeffs());
  EXPECT_EQ(a.graph.edges[0].measurement.coeffs(), b.graph.edges[0].measurement.coeffs());
  EXPECT_EQ(a.graph.edges[0].information, b.graph.edges[0].information);
  EXPECT_EQ(b.graph.initial[1].translation(), Eigen::Vector2d(1, 2));
}

// ---- tags ---------------------------------------------------------------------------------------

TEST(G2oTags, TagOfTheOtherDimensionIsAnErrorNamingLineAndTag) {
  const std::string in3 = vertex3(0) + vertex3(1) + edge2(0, 1);
  expect_all(error_of<SE3d>(in3), {"mem.g2o:3:", "EDGE_SE2", "expected a 3D g2o tag"});
  const std::string in2 = vertex2(0) + "VERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n" + edge2(0, 1);
  expect_all(error_of<SE2d>(in2), {"mem.g2o:2:", "'VERTEX_SE3:QUAT'", "expected a 2D g2o tag"});
}

TEST(G2oTags, UnknownTagIsAnErrorNamingLineAndTag) {
  const std::string text = vertex2(0) + vertex2(1) + "VERTEX_XY 5 1 2\n" + edge2(0, 1);
  expect_all(error_of<SE2d>(text), {"mem.g2o:3:", "'VERTEX_XY'", "skip_unknown_tags"});
}

TEST(G2oTags, SkippedTagsWarnOncePerTagWithCountAndLines) {
  const std::string text = "PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n" + vertex3(0) + vertex3(1) +
                           "VERTEX_XY 5 1 2\n" + edge3(0, 1) + "VERTEX_XY 6 1 2\n" + edge2(0, 1) +
                           "VERTEX_XY 7 1 2\n";
  pg::G2oReadOptions options;
  options.skip_unknown_tags = true;
  const auto file = read<SE3d>(text, options);
  EXPECT_EQ(file.graph.num_poses(), 2);
  EXPECT_EQ(file.graph.edges.size(), 1u);
  ASSERT_EQ(file.warnings.size(), 3u);  // one per distinct tag, none silent
  // a single line is named as the line; several are counted and listed
  expect_all(file.warnings[0], {"mem.g2o:1:", "skipped 1 line", "'PARAMS_SE3OFFSET'"});
  expect_all(file.warnings[1], {"mem.g2o: 3 lines with tag 'VERTEX_XY' skipped, lines 4, 6, 8"});
  EXPECT_FALSE(contains(file.warnings[1], "...")) << file.warnings[1];  // all 3 are listed
  expect_all(file.warnings[2], {"mem.g2o:7:", "skipped 1 line", "'EDGE_SE2'"});
}

// ---- fields -------------------------------------------------------------------------------------

TEST(G2oFields, WrongFieldCountNamesLineAndExpectedCount) {
  const std::string few = vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n";
  expect_all(error_of<SE2d>(few), {"mem.g2o:3:", "expected 12 fields", "got 11", "EDGE_SE2 0 1"});
  const std::string many = vertex2(0) + "VERTEX_SE2 1 0 0 0 0\n" + edge2(0, 1);
  expect_all(error_of<SE2d>(many), {"mem.g2o:2:", "expected 5 fields", "got 6"});
  const std::string few3 =
      vertex3(0) + vertex3(1) + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1" + kInfo2 + "\n";
  expect_all(error_of<SE3d>(few3), {"mem.g2o:3:", "expected 31 fields", "got 16"});
}

TEST(G2oFields, NonNumericTokenNamesFieldAndToken) {
  const std::string text = vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 abc 0" + kInfo2 + "\n";
  expect_all(error_of<SE2d>(text),
             {"mem.g2o:3:", "expected a number", "field 5 (dy)", "got 'abc'"});
  const std::string partly = vertex2(0) + "VERTEX_SE2 1 0 1.5x 0\n" + edge2(0, 1);
  expect_all(error_of<SE2d>(partly), {"mem.g2o:2:", "field 4 (y)", "got '1.5x'"});
  const std::string info = vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 1 0 0 1 - 1\n";
  expect_all(error_of<SE2d>(info), {"mem.g2o:3:", "field 11 (I23)", "got '-'"});
}

TEST(G2oFields, NonFiniteValuesAreErrors) {
  for (const std::string bad : {"nan", "inf", "-inf", "1e400", "-1e999", "NaN", "infinity"}) {
    const std::string text = vertex2(0) + "VERTEX_SE2 1 " + bad + " 0 0\n" + edge2(0, 1);
    expect_all(error_of<SE2d>(text),
               {"mem.g2o:2:", "expected a finite number", "field 3 (x)", "got '" + bad + "'"});
  }
  const std::string info = vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 nan\n";
  expect_all(error_of<SE2d>(info), {"mem.g2o:3:", "field 12 (I33)", "got 'nan'"});
}

TEST(G2oFields, IdsMustBeNonNegativeIntegers) {
  for (const std::string bad : {"-1", "1.0", "1e2", "x", "+1", "99999999999"}) {
    const std::string text =
        vertex2(0) + vertex2(1) + "EDGE_SE2 0 " + bad + " 1 0 0" + kInfo2 + "\n";
    expect_all(error_of<SE2d>(text), {"mem.g2o:3:", "expected a non-negative integer id",
                                      "field 3 (j)", "got '" + bad + "'"});
  }
  expect_all(error_of<SE2d>("VERTEX_SE2 -2 0 0 0\n" + vertex2(1) + edge2(0, 1)),
             {"mem.g2o:1:", "field 2 (id)", "got '-2'"});
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1) + edge2(0, 1) + "FIX 0 a\n"),
             {"mem.g2o:4:", "non-negative integer id", "got 'a'"});
}

TEST(G2oFields, SubnormalAndSignedNumbersAreReadAsTheValuesTheyAre) {
  const std::string text =
      "VERTEX_SE2 0 4.9e-324 -1e-310 +0.25\nVERTEX_SE2 1 1e-400 -2e-324 0\n"
      "EDGE_SE2 0 1 2.2250738585072014e-308 1e-320 0 1 1e-310 0 1 0 1\n";
  const auto file = read<SE2d>(text);
  const double denorm_min = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(file.graph.initial[0].translation()(0), denorm_min);
  EXPECT_EQ(file.graph.initial[0].translation()(1), -1e-310);
  EXPECT_NE(file.graph.initial[0].translation()(1), 0.0);
  EXPECT_EQ(file.graph.initial[0].angle(), 0.25);
  // below half the smallest subnormal: from_chars reports out of range, the value is +-0
  EXPECT_EQ(file.graph.initial[1].translation()(0), 0.0);
  EXPECT_EQ(file.graph.initial[1].translation()(1), 0.0);
  EXPECT_TRUE(std::signbit(file.graph.initial[1].translation()(1)));
  EXPECT_EQ(file.graph.edges[0].measurement.translation()(0), std::numeric_limits<double>::min());
  EXPECT_EQ(file.graph.edges[0].measurement.translation()(1), 1e-320);
  EXPECT_EQ(file.graph.edges[0].information(0, 1), 1e-310);
  EXPECT_EQ(file.graph.edges[0].information(1, 0), 1e-310);
  EXPECT_TRUE(file.warnings.empty());
}

// ---- vertices, edges, ids
// ------------------------------------------------------------------------

TEST(G2oStructure, DuplicateVertexIdIsAnError) {
  const std::string text = vertex2(0) + vertex2(1) + "VERTEX_SE2 1 5 5 0\n" + edge2(0, 1);
  expect_all(error_of<SE2d>(text), {"mem.g2o:3:", "expected a new vertex id", "line 2", "got '1'"});
}

TEST(G2oStructure, SelfEdgeIsAnError) {
  const std::string text = vertex2(0) + vertex2(1) + edge2(0, 1) + edge2(1, 1);
  expect_all(error_of<SE2d>(text), {"mem.g2o:4:", "two different poses", "got '1 1'"});
}

TEST(G2oStructure, EdgeToAnIdWithoutVertexIsAnError) {
  const std::string text = vertex3(0) + vertex3(1) + edge3(0, 1) + edge3(1, 4);
  expect_all(error_of<SE3d>(text), {"mem.g2o:4:", "VERTEX_SE3:QUAT", "got '4'"});
}

TEST(G2oStructure, NoEdgesIsAFileLevelError) {
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1)),
             {"mem.g2o", "whole file", "at least one EDGE_SE2", "got none"});
  expect_all(error_of<SE3d>("# empty\n"), {"mem.g2o", "whole file", "EDGE_SE3:QUAT"});
}

TEST(G2oStructure, VertexWithoutEdgeWarnsAndIsKept) {
  const auto file = read<SE2d>(vertex2(0) + vertex2(1) + vertex2(2) + edge2(0, 1));
  EXPECT_EQ(file.graph.num_poses(), 3);
  ASSERT_EQ(file.warnings.size(), 1u);
  expect_all(file.warnings[0], {"mem.g2o:3:", "VERTEX_SE2 2", "no edge"});

  // several: one warning with the count and their lines, at the first of them
  const auto many = read<SE2d>(vertex2(0) + vertex2(1) + vertex2(2) + vertex2(3) + edge2(1, 2));
  EXPECT_EQ(many.graph.num_poses(), 4);
  ASSERT_EQ(many.warnings.size(), 1u);
  expect_all(many.warnings[0], {"mem.g2o: 2 VERTEX_SE2 vertices have no edge", "lines 1, 4"});
}

TEST(G2oStructure, NoVertexLinesTakesPosesFromEdgesAndWarns) {
  // A chain 10 -> 20 -> 30 of unit forward steps with quarter turns, ids not 0..n-1.
  const std::string text =
      "EDGE_SE2 10 20 1 0 1.5707963267948966" + kInfo2 + "\nEDGE_SE2 30 20 -1 0 0" + kInfo2 + "\n";
  const auto file = read<SE2d>(text);
  ASSERT_EQ(file.graph.num_poses(), 3);
  EXPECT_EQ(file.graph.ids, (std::vector<int>{10, 20, 30}));
  ASSERT_EQ(file.warnings.size(), 1u);
  expect_all(file.warnings[0], {"mem.g2o", "whole file", "no VERTEX_SE2", "spanning tree"});
  // X_20 = Z_10,20; X_30 = X_20 Z_30,20^-1 = X_20 (1 0 0): one step along the turned x axis.
  EXPECT_TRUE(file.graph.initial[0].isApprox(SE2d::Identity(), 0));
  EXPECT_NEAR((file.graph.initial[2].translation() - Eigen::Vector2d(1, 1)).norm(), 0, 1e-15);
}

TEST(G2oStructure, NoVertexLinesWithSeveralComponentsWarnsTwice) {
  const auto file = read<SE3d>(edge3(0, 1) + edge3(5, 6) + edge3(6, 7));
  EXPECT_EQ(file.graph.num_poses(), 5);
  ASSERT_EQ(file.warnings.size(), 2u);
  expect_all(file.warnings[1], {"mem.g2o", "2 connected components"});
  EXPECT_TRUE(file.graph.initial[2].isApprox(SE3d::Identity(), 0));  // id 5 roots its component
}

TEST(G2oIds, PosesAreSortedByIdAndIdsKeptWhenNotContiguous) {
  const std::string text = "VERTEX_SE2 7 7 0 0\nVERTEX_SE2 3 3 0 0\nVERTEX_SE2 12 12 0 0\n" +
                           edge2(3, 7) + edge2(12, 7) + "FIX 12 3 12\n";
  const auto file = read<SE2d>(text);
  EXPECT_EQ(file.graph.ids, (std::vector<int>{3, 7, 12}));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(file.graph.initial[k].translation()(0), file.graph.id(k));
  EXPECT_EQ(file.graph.edges[0].i, 0);
  EXPECT_EQ(file.graph.edges[0].j, 1);
  EXPECT_EQ(file.graph.edges[1].i, 2);
  EXPECT_EQ(file.graph.edges[1].j, 1);
  EXPECT_EQ(file.graph.fixed, (std::vector<int>{0, 2}));  // indices, sorted, each once
}

TEST(G2oIds, ContiguousIdsInAnyOrderLeaveIdsEmpty) {
  const auto file = read<SE2d>("VERTEX_SE2 1 1 0 0\n" + vertex2(0) + edge2(0, 1) + "FIX 1\n");
  EXPECT_TRUE(file.graph.ids.empty());
  EXPECT_EQ(file.graph.initial[1].translation()(0), 1.0);
  EXPECT_EQ(file.graph.fixed, (std::vector<int>{1}));
}

// Pose 0 (the lowest id, here on the second line) away from the origin is kept as read, in 2D
// and 3D: not moved to the origin, not fixed, no warning, the other poses as read too.
// Translations are exact; angles and quaternions go through cos/sin or a normalization: 1e-15.
TEST(G2oIds, PoseZeroAwayFromTheOriginIsKeptAsRead) {
  const auto file2 = read<SE2d>("VERTEX_SE2 4 1 2 0.5\nVERTEX_SE2 2 -4 7.5 -2.5\n" + edge2(2, 4));
  EXPECT_TRUE(file2.warnings.empty());
  EXPECT_TRUE(file2.graph.fixed.empty());
  EXPECT_EQ(file2.graph.ids, (std::vector<int>{2, 4}));
  const SE2d x0 = file2.graph.initial[0], x1 = file2.graph.initial[1];
  EXPECT_EQ(x0.translation(), Eigen::Vector2d(-4, 7.5));
  EXPECT_NEAR(x0.angle(), -2.5, 1e-15);
  EXPECT_EQ(x1.translation(), Eigen::Vector2d(1, 2));
  EXPECT_NEAR(x1.angle(), 0.5, 1e-15);

  const auto file3 =
      read<SE3d>("VERTEX_SE3:QUAT 0 3 -1 2 0 0.6 0 0.8\n" + vertex3(1) + edge3(0, 1));
  EXPECT_TRUE(file3.warnings.empty());
  EXPECT_TRUE(file3.graph.fixed.empty());
  const SE3d& y0 = file3.graph.initial[0];
  EXPECT_EQ(y0.translation(), Eigen::Vector3d(3, -1, 2));
  EXPECT_LT((y0.coeffs().tail<4>() - Eigen::Vector4d(0, 0.6, 0, 0.8)).norm(), 1e-15);  // x y z w
  EXPECT_TRUE(file3.graph.initial[1].isApprox(SE3d::Identity(), 0));
}

TEST(G2oIds, FixOfAnUnknownIdIsAnError) {
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1) + edge2(0, 1) + "FIX 0 2\n"),
             {"mem.g2o:4:", "expected the id of a pose after FIX", "got '2'"});
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1) + edge2(0, 1) + "FIX\n"),
             {"mem.g2o:4:", "at least one id after FIX"});
}

TEST(G2oEdges, RepeatedEdgesAreKeptWithOneWarning) {
  const std::string vertices = vertex2(0) + vertex2(1) + vertex2(2);
  const auto once = read<SE2d>(vertices + edge2(0, 1) + edge2(1, 2) + edge2(1, 0));
  EXPECT_EQ(once.graph.edges.size(), 3u);
  ASSERT_EQ(once.warnings.size(), 1u);
  expect_all(once.warnings[0], {"mem.g2o:6:", "EDGE_SE2 1 0", "line 4", "independent"});

  const auto twice = read<SE2d>(vertices + edge2(0, 1) + edge2(1, 2) + edge2(1, 0) + edge2(0, 1));
  EXPECT_EQ(twice.graph.edges.size(), 4u);
  ASSERT_EQ(twice.warnings.size(), 1u);
  expect_all(twice.warnings[0],
             {"mem.g2o: 2 edges repeat an earlier edge", "independent", "lines 6, 7"});
}

// ---- quaternions ------------------------------------------------------------------------------

TEST(G2oQuaternion, NearlyUnitIsNormalizedAndOthersAreErrors) {
  const double s = 1.0005 / std::sqrt(2.0);  // |q| = 1.0005, inside the default 1e-3
  std::ostringstream q;
  q.precision(17);
  q << s << " 0 0 " << s;
  const auto file =
      read<SE3d>("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1.0009\n" + vertex3(1) + edge3(0, 1, q.str()));
  EXPECT_NEAR(file.graph.edges[0].measurement.coeffs().tail<4>().norm(), 1, 1e-15);  // rounding
  EXPECT_NEAR(file.graph.edges[0].measurement.coeffs()(3), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(file.graph.initial[0].coeffs()(6), 1.0);

  expect_all(error_of<SE3d>(vertex3(0) + vertex3(1) + edge3(0, 1, "0 0 0 1.002")),
             {"mem.g2o:3:", "expected a unit quaternion", "|q| = 1.002", "got '0 0 0 1.002'"});
  expect_all(error_of<SE3d>("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 0\n" + vertex3(1) + edge3(0, 1)),
             {"mem.g2o:1:", "non-zero quaternion", "got '0 0 0 0'"});
  pg::G2oReadOptions loose;
  loose.quaternion_tolerance = 0.01;
  EXPECT_NO_THROW(read<SE3d>(vertex3(0) + vertex3(1) + edge3(0, 1, "0 0 0 1.002"), loose));
}

// ---- information matrices
// ------------------------------------------------------------------------

TEST(G2oInformation, PositiveDefiniteIsUsedAsReadWithAnExactSquareRoot) {
  const auto file = read<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 50 3 -7 40 2 900\n");
  const Eigen::Matrix3d& info = file.graph.edges[0].information;
  Eigen::Matrix3d expected;
  expected << 50, 3, -7, 3, 40, 2, -7, 2, 900;
  EXPECT_EQ(info, expected);  // as read, bit for bit
  const Eigen::Matrix3d& L = file.graph.edges[0].sqrt_information;
  // an eigendecomposition reproduces Omega to a few eps of |Omega|
  EXPECT_LT(relative_difference(Eigen::Matrix3d(L.transpose() * L), expected), 1e-14);
  EXPECT_TRUE(file.warnings.empty());
}

TEST(G2oInformation, NearlySingularPositiveDefiniteDoesNotWarn) {
  // eigenvalues 1e-9 .. 1e4 (condition 1e13, like parking-garage), rotated off the axes
  const Eigen::Matrix<double, 6, 6> R =
      SE3d::exp((Eigen::Matrix<double, 6, 1>() << 0, 0, 0, 0.3, -0.2, 0.5).finished()).Ad();
  Eigen::Matrix<double, 6, 1> lambda;
  lambda << 1e4, 1e3, 10, 1, 1e-5, 1e-9;
  const Eigen::Matrix<double, 6, 6> omega = R * lambda.asDiagonal() * R.transpose();
  std::ostringstream s;
  s.precision(17);
  s << vertex3(0) << vertex3(1) << "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) s << ' ' << omega(r, c);
  const auto file = read<SE3d>(s.str());
  EXPECT_TRUE(file.warnings.empty());
  const auto& e = file.graph.edges[0];
  EXPECT_LT(relative_difference(
                Eigen::Matrix<double, 6, 6>(e.sqrt_information.transpose() * e.sqrt_information),
                e.information),
            1e-14);                                             // a few eps of |Omega|
  EXPECT_LT(relative_difference(e.information, omega), 1e-15);  // 17 digits round trip
}

TEST(G2oInformation, IndefiniteIsRepairedWithAWarning) {
  // [[1 2 0], [2 1 0], [0 0 1]] has eigenvalues -1, 1, 3
  const auto file = read<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 1 2 0 1 0 1\n");
  ASSERT_EQ(file.warnings.size(), 1u);
  expect_all(file.warnings[0],
             {"mem.g2o:3:", "not positive definite", "smallest eigenvalue -1", "raised to 3e-12"});
  const auto& e = file.graph.edges[0];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e.information);
  EXPECT_NEAR(eig.eigenvalues()(0), 3e-12, 1e-15);  // eigenvalue rounding ~ eps * 3
  EXPECT_NEAR(eig.eigenvalues()(1), 1, 1e-14);
  EXPECT_NEAR(eig.eigenvalues()(2), 3, 1e-14);
  EXPECT_EQ(e.information, e.information.transpose());
  EXPECT_LT(
      relative_difference(Eigen::Matrix3d(e.sqrt_information.transpose() * e.sqrt_information),
                          e.information),
      1e-14);
}

TEST(G2oInformation, SingularIsRepairedAndAllSubnormalIsRaisedToNormal) {
  pg::G2oReadOptions options;
  options.eigenvalue_floor = 1e-6;
  const auto singular =
      read<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 4 0 0 0 0 2\n", options);
  ASSERT_EQ(singular.warnings.size(), 1u);
  expect_all(singular.warnings[0], {"smallest eigenvalue 0", "raised to 4e-06"});
  EXPECT_DOUBLE_EQ(singular.graph.edges[0].information(1, 1), 4e-6);

  const auto tiny =
      read<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 1e-310 0 0 1e-310 0 4.9e-324\n");
  ASSERT_EQ(tiny.warnings.size(), 1u);
  expect_all(tiny.warnings[0], {"mem.g2o:3:", "not positive definite"});
  const double dbl_min = std::numeric_limits<double>::min();
  const auto& e = tiny.graph.edges[0];
  EXPECT_LT(
      relative_difference(e.information, Eigen::Matrix3d(dbl_min * Eigen::Matrix3d::Identity())),
      1e-15);
  const Eigen::Matrix3d ltl = e.sqrt_information.transpose() * e.sqrt_information;
  EXPECT_LT(relative_difference(ltl, e.information), 1e-14);
}

// 9 repaired matrices among good ones: one warning at the first, with the count and the first
// 5 lines; the matrices are repaired all the same.
TEST(G2oInformation, ManyRepairsWarnOnceWithCountAndFirstLines) {
  std::string text = vertex2(0) + vertex2(1) + vertex2(2);
  const std::string indefinite = " 1 2 0 1 0 1";  // eigenvalues -1, 1, 3
  std::vector<int> repaired_lines;
  for (int k = 0; k < 12; ++k) {
    const bool bad = k % 4 != 1;  // lines 4, 6, 7, 8, 10, 11, 12, 14, 15
    text += edge2(k % 2, 2, bad ? indefinite : kInfo2);
    if (bad) repaired_lines.push_back(4 + k);
  }
  const auto file = read<SE2d>(text);
  ASSERT_EQ(repaired_lines.size(), 9u);
  ASSERT_EQ(file.warnings.size(), 2u);  // the repairs, and the repeated edges
  const std::string& w = file.warnings[0];
  expect_all(w, {"mem.g2o: 9 information matrices repaired", "not positive definite",
                 "lines 4, 6, 7, 8, 10, ..."});
  EXPECT_FALSE(contains(w, "11")) << w;  // only the first 5 lines are listed
  expect_all(file.warnings[1], {"mem.g2o: 10 edges repeat", "lines 6, 7, 8, 9, 10, ..."});
  for (const int line : repaired_lines) {
    const auto& e = file.graph.edges[static_cast<std::size_t>(line - 4)];
    ASSERT_TRUE(e.information_in_file.has_value()) << line;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e.information);
    EXPECT_GT(eig.eigenvalues()(0), 0) << line;
  }
  EXPECT_FALSE(file.graph.edges[1].information_in_file.has_value());  // line 5 was good
}

TEST(G2oInformation, NoPositiveDirectionIsAnError) {
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 0 0 0 0 0 0\n"),
             {"mem.g2o:3:", "positive direction", "got '0 0 0 0 0 0'"});
  expect_all(error_of<SE2d>(vertex2(0) + vertex2(1) + "EDGE_SE2 0 1 1 0 0 -1 0 0 -2 0 -1\n"),
             {"mem.g2o:3:", "largest eigenvalue -1"});
}

// ---- options, files, streams
// -----------------------------------------------------------------------

TEST(G2oRead, OptionsAreChecked) {
  pg::G2oReadOptions options;
  options.eigenvalue_floor = 0;
  const auto reads = [&] { read<SE2d>(vertex2(0) + vertex2(1) + edge2(0, 1), options); };
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(reads, {"read_g2o", "eigenvalue_floor = 0"}));
  options = {};
  options.quaternion_tolerance = -1;
  EXPECT_TRUE(
      ThrowsNaming<std::invalid_argument>(reads, {"read_g2o", "quaternion_tolerance = -1"}));
}

TEST(G2oRead, AnErrorOnTheLastLineReturnsNothing) {
  // Everything before the bad line is valid; the reader throws instead of returning a prefix.
  std::string text;
  for (int k = 0; k < 50; ++k) text += vertex2(k);
  for (int k = 0; k + 1 < 50; ++k) text += edge2(k, k + 1);
  EXPECT_NO_THROW(read<SE2d>(text));
  expect_all(error_of<SE2d>(text + "EDGE_SE2 3 4 1 0 0 1 0 0 1 0\n"), {"mem.g2o:100:"});
}

TEST(G2oRead, MissingFileNamesIt) {
  const std::string path = "/nonexistent-liekit-dir/graph.g2o";
  try {
    pg::read_g2o<SE2d>(path);
    ADD_FAILURE() << "no G2oError";
  } catch (const pg::G2oError& e) {
    expect_all(e.what(), {path, "cannot open"});
  }
  EXPECT_TRUE(ThrowsNaming<pg::G2oError>([&] { pg::g2o_dimension(path); }, {path, "cannot open"}));
}

TEST(G2oDimension, FromTheFirstTagAndErrorsWhenNoneOrMixed) {
  const auto dimension = [](const std::string& text) {
    std::istringstream in(text);
    return pg::g2o_dimension(in, kName);
  };
  EXPECT_EQ(dimension("# x\nPARAMS_SE3OFFSET 0\n" + vertex2(0) + edge2(0, 1)), 2);
  EXPECT_EQ(dimension(edge3(0, 1)), 3);
  try {
    dimension(vertex3(0) + "\n" + edge2(0, 1));
    ADD_FAILURE() << "no G2oError";
  } catch (const pg::G2oError& e) {
    expect_all(e.what(), {"mem.g2o:3:", "expected a 3D tag", "line 1", "got 'EDGE_SE2'"});
  }
  try {
    dimension("FIX 0\n# none\n");
    ADD_FAILURE() << "no G2oError";
  } catch (const pg::G2oError& e) {
    expect_all(e.what(), {"mem.g2o", "whole file", "got none"});
  }
}

// ---- spanning tree ------------------------------------------------------------------------------

template <class G>
std::vector<G> random_poses(int n, std::mt19937_64& urbg) {
  std::vector<G> x{G::Identity()};
  for (int k = 1; k < n; ++k) x.push_back(G::Random(urbg));
  return x;
}

template <class G>
pg::Edge<G> exact_edge(const std::vector<G>& x, int i, int j) {
  pg::Edge<G> e;
  e.i = i;
  e.j = j;
  e.measurement = x[static_cast<std::size_t>(i)].between(x[static_cast<std::size_t>(j)]);
  e.information.setIdentity();
  e.sqrt_information.setIdentity();
  return e;
}

template <class G>
class SpanningTree : public ::testing::Test {};
using Groups = ::testing::Types<SE2d, SE3d>;
TYPED_TEST_SUITE(SpanningTree, Groups);

TYPED_TEST(SpanningTree, RecoversANoiselessTreeWalkedBothWays) {
  using G = TypeParam;
  std::mt19937_64 urbg(7);
  const int n = 30;
  const std::vector<G> x = random_poses<G>(n, urbg);
  std::vector<pg::Edge<G>> edges;
  std::uniform_int_distribution<int> coin(0, 1);
  for (int k = 1; k < n; ++k) {
    const int parent = std::uniform_int_distribution<int>(0, k - 1)(urbg);
    edges.push_back(coin(urbg) ? exact_edge(x, parent, k) : exact_edge(x, k, parent));
  }
  for (int k = 0; k + 5 < n; k += 3) edges.push_back(exact_edge(x, k + 5, k));  // loop closures
  int components = -1;
  const std::vector<G> y = pg::spanning_tree_initial(n, edges, &components);
  EXPECT_EQ(components, 1);
  ASSERT_EQ(y.size(), x.size());
  EXPECT_TRUE(y[0].isApprox(G::Identity(), 0));
  // composing at most n unit-size motions: rounding grows like n * eps
  for (int k = 0; k < n; ++k) EXPECT_TRUE(y[k].isApprox(x[k], 1e-13)) << k;
}

TYPED_TEST(SpanningTree, EachComponentIsRootedAtItsLowestIndex) {
  using G = TypeParam;
  std::mt19937_64 urbg(3);
  const std::vector<G> x = random_poses<G>(7, urbg);
  // components {0, 2}, {1, 4, 5} (walked from 1), {3}, {6}; a self-loop is ignored
  const std::vector<pg::Edge<G>> edges{exact_edge(x, 2, 0), exact_edge(x, 4, 1),
                                       exact_edge(x, 4, 5), exact_edge(x, 3, 3)};
  int components = 0;
  const std::vector<G> y = pg::spanning_tree_initial(7, edges, &components);
  EXPECT_EQ(components, 4);
  EXPECT_TRUE(y[1].isApprox(G::Identity(), 0));
  EXPECT_TRUE(y[3].isApprox(G::Identity(), 0));
  EXPECT_TRUE(y[6].isApprox(G::Identity(), 0));
  EXPECT_TRUE(y[2].isApprox(x[2], 1e-14));
  // relative poses inside a component are recovered
  EXPECT_TRUE(y[1].between(y[5]).isApprox(x[1].between(x[5]), 1e-13));
  EXPECT_TRUE(y[4].isApprox(x[1].between(x[4]), 1e-13));
  EXPECT_TRUE(pg::spanning_tree_initial<G>(0, {}).empty());
}

TYPED_TEST(SpanningTree, BadIndicesThrow) {
  using G = TypeParam;
  std::mt19937_64 urbg(1);
  const std::vector<G> x = random_poses<G>(3, urbg);
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::spanning_tree_initial(2, std::vector<pg::Edge<G>>{exact_edge(x, 0, 2)}); },
      {"spanning_tree_initial", "edge 0 joins poses 0 and 2, outside 0..1"}));
  pg::Edge<G> negative = exact_edge(x, 0, 1);
  negative.i = -1;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::spanning_tree_initial(3, std::vector<pg::Edge<G>>{negative}); },
      {"spanning_tree_initial", "edge 0 joins poses -1 and 1, outside 0..2"}));
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([] { pg::spanning_tree_initial<G>(-1, {}); },
                                                  {"spanning_tree_initial", "num_poses", "-1"}));
}

// ---- write / read round trips
// ---------------------------------------------------------------------

template <class G>
pg::Graph<G> random_graph(std::mt19937_64& urbg) {
  pg::Graph<G> graph;
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    graph.initial.push_back(G::Random(urbg));
    graph.ids.push_back(3 * k + 5);
  }
  std::normal_distribution<double> normal;
  for (int k = 0; k < n; ++k) {
    for (const int step : {1, 4}) {
      if (k + step >= n) continue;
      pg::Edge<G> e;
      e.i = (step == 4) ? k + step : k;  // some edges point backwards
      e.j = (step == 4) ? k : k + step;
      e.measurement = G::Random(urbg);
      typename G::Jacobian A;
      for (int r = 0; r < G::Dof; ++r)
        for (int c = 0; c < G::Dof; ++c) A(r, c) = normal(urbg);
      e.information = A * A.transpose() + 0.1 * G::Jacobian::Identity();
      e.information = (0.5 * (e.information + e.information.transpose())).eval();
      e.sqrt_information = e.information.llt().matrixU();
      graph.edges.push_back(e);
    }
  }
  graph.fixed = {0, 7};
  return graph;
}

template <class G>
void expect_same_graph(const pg::Graph<G>& a, const pg::Graph<G>& b, double tol) {
  ASSERT_EQ(a.num_poses(), b.num_poses());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EQ(a.fixed, b.fixed);
  for (int k = 0; k < a.num_poses(); ++k)
    EXPECT_TRUE(a.initial[k].isApprox(b.initial[k], tol)) << k;
  for (std::size_t k = 0; k < a.edges.size(); ++k) {
    const auto &ea = a.edges[k], &eb = b.edges[k];
    EXPECT_EQ(ea.i, eb.i);
    EXPECT_EQ(ea.j, eb.j);
    EXPECT_TRUE(ea.measurement.isApprox(eb.measurement, tol)) << k;
    EXPECT_LE(relative_difference(ea.information, eb.information), tol) << k;
  }
}

template <class G>
class G2oRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(G2oRoundTrip, Groups);

TYPED_TEST(G2oRoundTrip, WriteThenReadGivesTheSameGraph) {
  using G = TypeParam;
  std::mt19937_64 urbg(11);
  const pg::Graph<G> graph = random_graph<G>(urbg);
  std::stringstream s;
  pg::write_g2o(s, graph, graph.initial);
  const auto file = pg::read_g2o<G>(s, "round-trip");
  EXPECT_TRUE(file.warnings.empty());
  // 17 digits reproduce every double; angle / quaternion renormalisation adds ~1 eps
  expect_same_graph(graph, file.graph, 1e-15);
  for (const auto& e : file.graph.edges) {
    EXPECT_EQ(e.information, e.information.transpose());
  }
  EXPECT_TRUE(contains(s.str(), "\nFIX 5 26\n"));  // one FIX line with the file ids
}

TEST(G2oWrite, QuaternionsAreWrittenWithNonNegativeW) {
  pg::Graph<SE3d> graph;
  Eigen::Matrix<double, 7, 1> c;
  c << 1, 2, 3, 0.5, -0.5, 0.5, -0.5;
  graph.initial = {SE3d::Identity(), SE3d::from_coeffs_unchecked(c)};
  pg::Edge<SE3d> e;
  e.i = 0;
  e.j = 1;
  e.measurement = graph.initial[1];
  e.information.setIdentity();
  e.sqrt_information.setIdentity();
  graph.edges.push_back(e);
  std::ostringstream s;
  pg::write_g2o(s, graph, graph.initial);
  EXPECT_TRUE(contains(s.str(), "VERTEX_SE3:QUAT 1 1 2 3 -0.5 0.5 -0.5 0.5\n")) << s.str();
  EXPECT_TRUE(contains(s.str(), "EDGE_SE3:QUAT 0 1 1 2 3 -0.5 0.5 -0.5 0.5 1 0 0 0 0 0 1"))
      << s.str();
  EXPECT_FALSE(contains(s.str(), "FIX"));
}

TEST(G2oWrite, InconsistentInputThrowsBeforeWriting) {
  std::mt19937_64 urbg(2);
  pg::Graph<SE2d> graph = random_graph<SE2d>(urbg);
  std::ostringstream s;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::write_g2o(s, graph, std::vector<SE2d>(3)); },
      {"write_g2o", "(" + std::to_string(graph.num_poses()) + "), got 3"}));
  graph.edges[0].j = 99;
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::write_g2o(s, graph, graph.initial); },
      {"write_g2o", "edge 0 joins poses " + std::to_string(graph.edges[0].i) + " and 99"}));
  EXPECT_TRUE(s.str().empty());
  graph = random_graph<SE2d>(urbg);
  std::ostringstream failed;
  failed.setstate(std::ios::badbit);
  EXPECT_TRUE(ThrowsNaming<std::runtime_error>([&] { pg::write_g2o(failed, graph, graph.initial); },
                                               {"write_g2o", "stream failed"}));
}

TEST(G2oWrite, PathOverloadReplacesAtomicallyAndKeepsTheOldFileOnFailure) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("liekit_test_g2o_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  const std::string path = (dir / "graph.g2o").string();
  std::mt19937_64 urbg(5);
  const pg::Graph<SE3d> graph = random_graph<SE3d>(urbg);
  {
    std::ofstream old(path);
    old << "old contents\n";
  }
  pg::write_g2o(path, graph, graph.initial);
  const auto file = pg::read_g2o<SE3d>(path);
  expect_same_graph(graph, file.graph, 1e-15);
  EXPECT_EQ(pg::g2o_dimension(path), 3);

  // invalid input: nothing is touched
  const std::string before = [&] {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_TRUE(ThrowsNaming<std::invalid_argument>(
      [&] { pg::write_g2o(path, graph, std::vector<SE3d>(2)); }, {"write_g2o", "got 2"}));
  {
    std::ifstream in(path);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), before);
  }
  // a folder that does not exist: G2oError naming the file
  const std::string missing = (dir / "no" / "graph.g2o").string();
  try {
    pg::write_g2o(missing, graph, graph.initial);
    ADD_FAILURE() << "no G2oError";
  } catch (const pg::G2oError& e) {
    expect_all(e.what(), {missing});
  }
  // no temporary file is left behind
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

// ---- the benchmark files
// --------------------------------------------------------------------------

std::string data_file(const std::string& name) {
  return std::string(LIEKIT_SHARED_DATA_DIR) + "/posegraph/" + name;
}

template <class G>
void check_benchmark_file(const std::string& name, int poses, int edges) {
  const std::string path = data_file(name);
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  EXPECT_EQ(pg::g2o_dimension(path), G::PointDim);
  const auto file = pg::read_g2o<G>(path);
  for (const std::string& w : file.warnings) ADD_FAILURE() << w;
  const pg::Graph<G>& graph = file.graph;
  EXPECT_EQ(graph.num_poses(), poses);
  EXPECT_EQ(static_cast<int>(graph.edges.size()), edges);
  EXPECT_TRUE(graph.ids.empty());  // ids are 0..N-1
  EXPECT_TRUE(graph.fixed.empty());
  EXPECT_TRUE(graph.initial[0].isApprox(G::Identity(), 0));
  double worst = 0;
  for (const auto& e : graph.edges) {
    ASSERT_EQ(e.information, e.information.transpose());
    const Eigen::SelfAdjointEigenSolver<typename G::Jacobian> eig(e.information);
    ASSERT_GT(eig.eigenvalues()(0), 0);
    const typename G::Jacobian ltl = e.sqrt_information.transpose() * e.sqrt_information;
    worst = std::max(worst, relative_difference(ltl, e.information));
  }
  // the eigendecomposition reproduces Omega to a few eps of |Omega|, whatever its condition
  EXPECT_LT(worst, 1e-12);
}

TEST(G2oBenchmarkFiles, Intel) {
  check_benchmark_file<SE2d>("intel.g2o", 1728, 2512);
}
TEST(G2oBenchmarkFiles, M3500) {
  check_benchmark_file<SE2d>("input_M3500_g2o.g2o", 3500, 5453);
}
TEST(G2oBenchmarkFiles, Sphere2500) {
  check_benchmark_file<SE3d>("sphere2500.g2o", 2500, 4949);
}
TEST(G2oBenchmarkFiles, ParkingGarage) {
  check_benchmark_file<SE3d>("parking-garage.g2o", 1661, 6275);
}
TEST(G2oBenchmarkFiles, TinyGrid3D) {
  check_benchmark_file<SE3d>("tinyGrid3D.g2o", 9, 11);
}

TEST(G2oBenchmarkFiles, IntelRoundTrip) {
  const std::string path = data_file("intel.g2o");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const auto file = pg::read_g2o<SE2d>(path);
  std::stringstream s;
  pg::write_g2o(s, file.graph, file.graph.initial);
  const auto again = pg::read_g2o<SE2d>(s, "intel-copy");
  EXPECT_TRUE(again.warnings.empty());
  expect_same_graph(file.graph, again.graph, 1e-15);  // 17 digits; theta -> (cos, sin) ~ 1 eps
}

}  // namespace test_g2o
