// telewalk bench nlp: replays recorded NLPs through every backend; output structure and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"
#include "solvers/nlp/nlp_recording.hpp"
#include "solvers/nlp/problem_families.hpp"

namespace {

using telewalk::testing::runTelewalk;
namespace fs = std::filesystem;
namespace nlp = telewalk::nlp;

fs::path recordFolder(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("telewalk_bench_nlp_" + name);
  fs::remove_all(dir);
  nlp::NlpRecord hs071;
  hs071.family = "hs071";
  hs071.x0 = (Eigen::VectorXd(4) << 1, 5, 5, 1).finished();
  nlp::writeNlpRecord(dir.string(), hs071);
  nlp::UnicycleMpcParameters p;
  p.knots = 10;
  nlp::NlpRecord mpc;
  mpc.family = "unicycle_mpc";
  mpc.parameters = p.toVector();
  mpc.x0 = Eigen::VectorXd::Zero(5 * p.knots + 3);
  mpc.seq = 1;
  nlp::writeNlpRecord(dir.string(), mpc);
  return dir;
}

TEST(BenchNlp, EveryBackendSolvesTheRecordsAndAgreesWithIpopt) {
  const fs::path dir = recordFolder("ok");
  const auto r = runTelewalk("bench nlp --problems " + dir.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(telewalk::testing::isJsonObject(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"problems\":2"), std::string::npos) << r.out;
  for (const char* solver : {"\"solver\":\"sqp\"", "\"solver\":\"ipopt\"", "\"solver\":\"nlopt-slsqp\""})
    EXPECT_NE(r.out.find(solver), std::string::npos) << solver << "\n" << r.out;
  EXPECT_NE(r.out.find("\"library\":\"Ipopt "), std::string::npos) << r.out;
  // sqp's entry comes first: both records solved at the default profile and on Ipopt's objective.
  const std::size_t sqp = r.out.find("\"solver\":\"sqp\"");
  const std::size_t next = r.out.find("\"solver\":\"ipopt\"");
  const std::string entry = r.out.substr(sqp, next - sqp);
  EXPECT_NE(entry.find("\"success_1e-6\":2"), std::string::npos) << entry;
  EXPECT_NE(entry.find("\"compared_with_ipopt\":2,\"objective_agrees_with_ipopt\":2"), std::string::npos) << entry;

  const auto text = runTelewalk("bench nlp --problems " + dir.string() + " --solvers sqp");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("bench nlp: 2 records"), std::string::npos) << text.out;
}

TEST(BenchNlp, BadInputExitsWithTwo) {
  const fs::path empty = fs::path(::testing::TempDir()) / "telewalk_bench_nlp_empty";
  fs::remove_all(empty);
  fs::create_directories(empty);
  auto r = runTelewalk("bench nlp --problems " + empty.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no .nlp records"), std::string::npos) << r.err;

  const fs::path dir = recordFolder("bad");
  std::ofstream(dir / "nlp_000009.nlp") << "telewalk-nlp-record 1\nfamily hs071\nseq x\n";
  r = runTelewalk("bench nlp --problems " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nlp_000009.nlp:3: seq: expected a finite number"), std::string::npos) << r.err;

  r = runTelewalk("bench nlp --problems " + recordFolder("solver").string() + " --solvers nope");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown NLP solver \"nope\""), std::string::npos) << r.err;
}

}  // namespace
