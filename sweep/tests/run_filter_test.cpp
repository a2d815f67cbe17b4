#include "run_filter.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dst/sweep/config_error.hpp"

namespace dst::sweep {
namespace {

dst::RunConfig WithJ(double J) {
  dst::RunConfig c;
  c.control.J = J;
  return c;
}

bool Selects(const std::string& condition, const dst::RunConfig& config) {
  return RunFilter::Parse({condition}).Matches(config);
}

// The ConfigError text Parse throws for one condition ("" if it does not throw).
std::string ErrorOf(const std::string& condition) {
  try {
    RunFilter::Parse({condition});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RunFilter, EmptyFilterSelectsEveryRun) {
  const RunFilter filter = RunFilter::Parse({});
  EXPECT_TRUE(filter.empty());
  EXPECT_TRUE(filter.Matches(WithJ(1e-5)));
}

TEST(RunFilter, RealKeysCompareAsNumbersWhateverTheSpelling) {
  // 1e-3, 0.001 and 1.0E-3 are one double; the run's value is the double itself.
  for (const char* spelling : {"1e-3", "0.001", "1.0E-3", "+1e-3", ".001"}) {
    SCOPED_TRACE(spelling);
    const std::string value = spelling;
    EXPECT_TRUE(Selects("control.J==" + value, WithJ(0.001)));
    EXPECT_TRUE(Selects("control.J=" + value, WithJ(1e-3)));
    EXPECT_FALSE(Selects("control.J!=" + value, WithJ(0.001)));
    EXPECT_TRUE(Selects("control.J>=" + value, WithJ(1e-3)));
    EXPECT_TRUE(Selects("control.J<=" + value, WithJ(1e-3)));
    EXPECT_FALSE(Selects("control.J>" + value, WithJ(1e-3)));
    EXPECT_FALSE(Selects("control.J<" + value, WithJ(1e-3)));
  }
  EXPECT_TRUE(Selects("control.J>1e-3", WithJ(1e-2)));
  EXPECT_FALSE(Selects("control.J>1e-3", WithJ(1e-5)));
  EXPECT_TRUE(Selects("control.J<1e-3", WithJ(1e-5)));
  EXPECT_FALSE(Selects("control.J<1e-3", WithJ(1.0000000000000002e-3)));
  // An integer VALUE on a real key is the same number.
  EXPECT_TRUE(Selects("control.J<1", WithJ(0.5)));
  EXPECT_TRUE(Selects("control.J==1", WithJ(1.0)));
}

TEST(RunFilter, WhitespaceAroundTheOperatorIsOptional) {
  for (const char* text : {"control.J>=1e-3", "control.J >= 1e-3", "  control.J\t>=1e-3 ", "control.J>= 1e-3"}) {
    SCOPED_TRACE(text);
    EXPECT_TRUE(Selects(text, WithJ(1e-2)));
    EXPECT_FALSE(Selects(text, WithJ(1e-4)));
  }
}

TEST(RunFilter, IntegerKeysCompareExactly) {
  dst::RunConfig c;
  c.system.seed = 3;
  c.system.n = 200;
  EXPECT_TRUE(Selects("system.seed==3", c));
  EXPECT_FALSE(Selects("system.seed==4", c));
  EXPECT_TRUE(Selects("system.seed!=4", c));
  EXPECT_TRUE(Selects("system.seed<4", c));
  EXPECT_TRUE(Selects("system.seed>=3", c));
  EXPECT_FALSE(Selects("system.seed>3", c));
  EXPECT_TRUE(Selects("system.seed>-1", c));  // a negative VALUE against an unsigned key
  EXPECT_TRUE(Selects("system.n<=200", c));
  EXPECT_TRUE(Selects("system.n<1e3", c));    // a real VALUE compares as a double
  EXPECT_TRUE(Selects("system.n==2e2", c));
  EXPECT_FALSE(Selects("system.n==200.5", c));
  // Above 2^53 doubles cannot tell neighbours apart; integer VALUEs still do.
  c.system.seed = 18446744073709551615ull;
  EXPECT_TRUE(Selects("system.seed==18446744073709551615", c));
  EXPECT_FALSE(Selects("system.seed==18446744073709551614", c));
  EXPECT_TRUE(Selects("system.seed>18446744073709551614", c));
}

TEST(RunFilter, TextKeysCompareTheirCanonicalText) {
  dst::RunConfig c;
  c.friction.model = dst::FrictionModel::kCriticalLoad;
  EXPECT_TRUE(Selects("friction.model==clm", c));
  EXPECT_TRUE(Selects("friction.model = clm", c));
  EXPECT_TRUE(Selects("friction.model==\"clm\"", c));  // one pair of quotes is dropped
  EXPECT_FALSE(Selects("friction.model==binary", c));
  EXPECT_TRUE(Selects("friction.model!=binary", c));
  EXPECT_FALSE(Selects("friction.model==clm_shifted", c));
  c.control.mode = dst::ControlMode::kVolume;
  EXPECT_TRUE(Selects("control.mode==volume", c));
  c.initial.from = "/data/a=b.h5";  // an '=' in the value stays in the value
  EXPECT_TRUE(Selects("initial.from==/data/a=b.h5", c));
  EXPECT_FALSE(Selects("initial.from==/data/a.h5", c));
}

TEST(RunFilter, EveryConditionMustHold) {
  dst::RunConfig c = WithJ(1e-2);
  c.system.seed = 2;
  const RunFilter filter = RunFilter::Parse({"control.J>=1e-3", "system.seed==2"});
  EXPECT_TRUE(filter.Matches(c));
  c.system.seed = 1;
  EXPECT_FALSE(filter.Matches(c));
  EXPECT_EQ(filter.Describe(), "--where 'control.J>=1e-3' --where 'system.seed==2'");
}

TEST(RunFilter, UnknownKeyNamesTheTextTheKeyAndTheClosestKeys) {
  const std::string error = ErrorOf("control.j>=1e-3");
  EXPECT_NE(error.find("--where 'control.j>=1e-3'"), std::string::npos) << error;
  EXPECT_NE(error.find("control.j: unknown key"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean 'control.J'?"), std::string::npos) << error;
  EXPECT_NE(error.find("control.J, control.mode, control.phi, control.rate"), std::string::npos) << error;
  // A section that does not exist either: the sections are listed.
  const std::string no_section = ErrorOf("J>=1e-3");
  EXPECT_NE(no_section.find("J: unknown key"), std::string::npos) << no_section;
  EXPECT_NE(no_section.find("the sections: contact, control, friction"), std::string::npos) << no_section;
}

TEST(RunFilter, BadOperatorNamesTheKeyAndTheOperators) {
  for (const char* text : {"control.J=>1e-3", "control.J<>1e-3", "control.J!1e-3", "control.J===1e-3"}) {
    SCOPED_TRACE(text);
    const std::string error = ErrorOf(text);
    EXPECT_NE(error.find(std::string("--where '") + text + "': control.J: operator '"), std::string::npos) << error;
    EXPECT_NE(error.find("is not one of ==, =, !=, <, <=, >, >="), std::string::npos) << error;
  }
  EXPECT_NE(ErrorOf("control.J").find("expected KEY OP VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf(">=1e-3").find("expected KEY OP VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf("control.J>=").find("control.J: no value after '>='"), std::string::npos);
}

TEST(RunFilter, OrderingATextKeyNamesTheKeyAndValue) {
  const std::string error = ErrorOf("friction.model<clm");
  EXPECT_NE(error.find("--where 'friction.model<clm': friction.model: '<' orders numbers"), std::string::npos)
      << error;
  EXPECT_NE(error.find("compare it with == or != only"), std::string::npos) << error;
  EXPECT_NE(ErrorOf("initial.from>=x").find("initial.from: '>=' orders numbers"), std::string::npos);
}

TEST(RunFilter, NonNumericValueOfANumberKeyNamesTheKeyAndValue) {
  for (const char* value : {"abc", "1e-3x", ".inf", "nan", "1,5", "true"}) {
    SCOPED_TRACE(value);
    const std::string error = ErrorOf(std::string("control.J>=") + value);
    EXPECT_NE(error.find(std::string("control.J: '") + value + "' is not a finite number (control.J is a real number"),
              std::string::npos)
        << error;
  }
  const std::string error = ErrorOf("system.seed==one");
  EXPECT_NE(error.find("system.seed: 'one' is not a finite number (system.seed is an integer"), std::string::npos)
      << error;
}

TEST(RunFilter, UnknownKeywordOfAnEnumKeyListsTheEngineKeywords) {
  const std::string error = ErrorOf("friction.model==colomb");
  EXPECT_NE(error.find("--where 'friction.model==colomb': friction.model: 'colomb' is not one of the engine's values"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("clm"), std::string::npos) << error;
}

RunTask Task(const std::string& id, double J, const std::string& warm_start_from = "") {
  RunTask task;
  task.run.id = id;
  task.run.resolved.config = WithJ(J);
  task.run.warm_start_from_id = warm_start_from;
  task.reason = "never run";
  return task;
}

std::vector<std::string> Ids(const std::vector<RunTask>& tasks) {
  std::vector<std::string> ids;
  for (const RunTask& t : tasks) ids.push_back(t.run.id);
  return ids;
}

TEST(RunFilter, SplitLeavesOutUnselectedRunsAndRunsWarmStartedFromThem) {
  // A chain along J descending: c (J=1e-4) starts from b (1e-3), b from a (1e-2).
  std::vector<RunTask> runs = {Task("a", 1e-2), Task("b", 1e-3, "a"), Task("c", 1e-4, "b"), Task("d", 1e-1)};
  const FilteredRuns split = SplitBySelection(runs, RunFilter::Parse({"control.J<=1e-3"}));
  // b and c are selected, but b needs a's run.h5, and a is not selected: both wait.
  EXPECT_EQ(Ids(split.selected), std::vector<std::string>{});
  EXPECT_EQ(Ids(split.left_out), (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_EQ(split.left_out[0].reason, "not selected by --where 'control.J<=1e-3'");
  EXPECT_EQ(split.left_out[1].reason, "its warm-start source a is left out by --where 'control.J<=1e-3'");

  const FilteredRuns top = SplitBySelection(runs, RunFilter::Parse({"control.J>=1e-3"}));
  EXPECT_EQ(Ids(top.selected), (std::vector<std::string>{"a", "b", "d"}));
  EXPECT_EQ(Ids(top.left_out), std::vector<std::string>{"c"});
  EXPECT_EQ(top.selected[1].reason, "never run");  // the selected keep why they run

  const FilteredRuns all = SplitBySelection(runs, RunFilter());
  EXPECT_EQ(Ids(all.selected), (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_TRUE(all.left_out.empty());
}

}  // namespace
}  // namespace dst::sweep
