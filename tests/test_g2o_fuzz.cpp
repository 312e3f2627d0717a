// The seeded, short fuzz run of the g2o reader that CI can afford (the libFuzzer target
// tests/fuzz/fuzz_g2o.cpp is for hour-long runs outside CI): mutations of the seed files in
// tests/fuzz/corpus (byte changes, hostile tokens, deleted, repeated and swapped lines,
// truncation), each read by both readers, which must accept it with every promise kept or
// reject it with a G2oError naming the file (tests/fuzz/g2o_check.hpp aborts otherwise).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/g2o_check.hpp"

namespace test_g2o_fuzz {

std::vector<std::string> seeds() {
  std::vector<std::string> out;
  for (const auto& entry : std::filesystem::directory_iterator(LIEKIT_FUZZ_CORPUS)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    out.push_back(s.str());
  }
  return out;
}

std::string mutate(std::string s, std::mt19937_64& urbg) {
  static const std::vector<std::string> tokens = {"nan",
                                                  "inf",
                                                  "-inf",
                                                  "-1",
                                                  "1e400",
                                                  "1e-320",
                                                  "4.9e-324",
                                                  "0",
                                                  "-0",
                                                  "+1",
                                                  ".5",
                                                  "1.",
                                                  "99999999999999999999",
                                                  "0x10",
                                                  "  ",
                                                  "\t",
                                                  "\n",
                                                  "\r\n",
                                                  "#",
                                                  "VERTEX_SE2",
                                                  "EDGE_SE2",
                                                  "VERTEX_SE3:QUAT",
                                                  "EDGE_SE3:QUAT",
                                                  "FIX",
                                                  "EDGE_SE2 0 0",
                                                  "VERTEX_XY",
                                                  "\0",
                                                  "\xff"};
  std::uniform_int_distribution<int> op(0, 6), count(1, 4);
  const int n = count(urbg);
  for (int k = 0; k < n && !s.empty(); ++k) {
    std::uniform_int_distribution<std::size_t> pos(0, s.size() - 1);
    switch (op(urbg)) {
      case 0:  // one byte to anything
        s[pos(urbg)] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(urbg));
        break;
      case 1: {  // a hostile token
        const auto& t =
            tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(urbg)];
        s.insert(pos(urbg), t);
        break;
      }
      case 2: {  // replace a field (the text between two spaces) by a token
        const std::size_t a = s.find(' ', pos(urbg));
        if (a == std::string::npos) break;
        const std::size_t b = s.find_first_of(" \n", a + 1);
        const auto& t =
            tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(urbg)];
        s.replace(a + 1, (b == std::string::npos ? s.size() : b) - a - 1, t);
        break;
      }
      case 3: {  // delete a range
        const std::size_t a = pos(urbg);
        s.erase(a, std::uniform_int_distribution<std::size_t>(1, 40)(urbg));
        break;
      }
      case 4: {  // repeat a line
        const std::size_t a = s.rfind('\n', pos(urbg));
        const std::size_t start = a == std::string::npos ? 0 : a + 1;
        const std::size_t end = s.find('\n', start);
        const std::string line =
            s.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
        s.insert(start, line);
        break;
      }
      case 5:  // truncate
        s.resize(pos(urbg));
        break;
      case 6: {  // swap the halves around a newline
        const std::size_t a = s.find('\n', pos(urbg));
        if (a != std::string::npos) s = s.substr(a + 1) + s.substr(0, a + 1);
        break;
      }
    }
  }
  return s;
}

TEST(G2oFuzz, MutatedFilesAreReadOrRejectedCleanly) {
  const auto corpus = seeds();
  ASSERT_GE(corpus.size(), 4u);
  for (const auto& s : corpus) EXPECT_TRUE(liekit_fuzz::check(s)) << "a seed must be valid";
  std::mt19937_64 urbg(20261214);
  int accepted = 0, rejected = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::string& seed = corpus[static_cast<std::size_t>(k) % corpus.size()];
    (liekit_fuzz::check(mutate(seed, urbg)) ? accepted : rejected)++;
  }
  // Both outcomes occur, so the run explores the reader's checks and its successful paths.
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(rejected, 1000);
  std::printf("g2o fuzz: %d accepted, %d rejected\n", accepted, rejected);
}

}  // namespace test_g2o_fuzz
