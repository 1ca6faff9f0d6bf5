// The script runner's verb table against the parser's: a verb the parser
// accepts but the runner has no handler for would only fail when a script
// reaches it, so every one of them is checked here, without a window.
#include <gtest/gtest.h>

#include "cutpoint/studio/script.h"
#include "cutpoint/studio/script_runner.h"

namespace cutpoint::studio {
namespace {

TEST(ScriptRunnerTable, EveryParsedVerbHasAHandler) {
  const std::vector<std::string> verbs = scriptVerbs();
  ASSERT_GT(verbs.size(), 30u);
  for (const std::string& verb : verbs) EXPECT_TRUE(ScriptRunner::runs(verb)) << verb;
  EXPECT_FALSE(ScriptRunner::runs("no-such-verb"));
}

}  // namespace
}  // namespace cutpoint::studio
