// Crash consistency: a store whose edit was killed half-way (a hot rollback
// journal, and pages of the unfinished transaction already in the file) is
// recovered before anything reads it, so readers, who open stores immutable,
// see the last committed state and never the half edit.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include "frontend/source.h"
#include "store/sqlite_db.h"
#include "tests/store_support.h"

namespace boxwood {
namespace {

// In a child process: an edit that bumps the generation and overwrites every
// cluster, with a page cache so small that the changed pages spill into the
// file before any commit; then the child is killed.
void kill_in_the_middle_of_an_edit(const std::string& path) {
  pid_t pid = ::fork();
  if (pid == 0) {
    Database db(path, OpenMode::ReadWrite);
    db.exec("PRAGMA cache_size=1");
    db.exec("BEGIN");
    db.exec("UPDATE meta SET value = '999' WHERE key = 'generation'");
    db.exec("UPDATE clusters SET data = zeroblob(length(data))");
    ::kill(::getpid(), SIGKILL);
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
}

TEST(StoreRecovery, AnInterruptedEditIsRolledBackBeforeAnyRead) {
  test::TempDir d;
  std::string path = d.path("city.db");
  test::build_builtin("city", path);
  std::string committed = test::slurp(path);
  Scene before = open_source(path, {});
  kill_in_the_middle_of_an_edit(path);
  // The premise: a hot journal, and a file that is no longer the committed one.
  ASSERT_TRUE(std::filesystem::exists(path + "-journal"));
  ASSERT_NE(test::slurp(path), committed);

  Scene after = open_source(path, {});
  EXPECT_EQ(after.generation, before.generation);
  EXPECT_FALSE(std::filesystem::exists(path + "-journal"));
  EXPECT_EQ(test::slurp(path), committed);
  // Every node reads back (the zeroed clusters would fail their checksums).
  std::vector<NodeId> todo{after.root.child};
  size_t seen = 0;
  while (!todo.empty() && seen < 5000) {
    NodePtr n = after.nodes->get(todo.back());
    todo.pop_back();
    ++seen;
    for (const Edge& e : n->children) todo.push_back(e.child);
  }
  EXPECT_GT(seen, 100u);
}

}  // namespace
}  // namespace boxwood
