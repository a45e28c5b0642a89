#include "damprig/core/output_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig {
namespace {

namespace fs = std::filesystem;

// A folder of the running test's own: ctest runs these tests as separate processes side by side,
// and the tests that count a folder's files saw each other's files in a shared one (a CI run failed
// CompleteFileAppearsAndNoTemporaryStays with 3 files where it expected 1).
fs::path scratch(const std::string& name) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return damprig::testing::scratch_path("damprig_output_file_test/" + test, name);
}

std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(Sha256, MatchesThePublishedTestVectors) {
  // FIPS 180-2 examples: "abc" and the empty message.
  const auto abc = scratch("abc.txt");
  std::ofstream(abc) << "abc";
  EXPECT_EQ(sha256_file(abc), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const auto empty = scratch("empty.txt");
  std::ofstream(empty).close();
  EXPECT_EQ(sha256_file(empty), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  fs::remove(abc);
  fs::remove(empty);
}

TEST(RequireFile, NamesAFolderAndAMissingFileAndPassesAFile) {
  const auto file = scratch("present.txt");
  std::ofstream(file) << "x";
  EXPECT_NO_THROW(require_file(file));
  const auto message_of = [](const fs::path& p) {
    try {
      require_file(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message_of(file.parent_path()),
            file.parent_path().string() + ": is a folder, not a file");
  EXPECT_EQ(message_of(scratch("absent.txt")), scratch("absent.txt").string() + ": no such file");
  // A checksum of a folder says so too (it read as an error "while checksumming").
  EXPECT_THROW(sha256_file(file.parent_path()), Error);
  fs::remove(file);
}

TEST(Sha256, OfATextMatchesThePublishedTestVectors) {
  EXPECT_EQ(sha256_text("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_text(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // FIPS 180-2's two-block message.
  EXPECT_EQ(sha256_text("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(AtomicWrite, CompleteFileAppearsAndNoTemporaryStays) {
  const auto target = scratch("result.csv");
  fs::remove(target);
  const auto before = files_in(target.parent_path());
  write_file_atomically(target, [](std::ostream& out) { out << "a,b\n1,2\n"; });
  std::ifstream in(target);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "a,b\n1,2\n");
  EXPECT_EQ(files_in(target.parent_path()), before + 1);
  fs::remove(target);
}

TEST(AtomicWrite, FailedWriterLeavesThePreviousFileUntouched) {
  const auto target = scratch("keep.csv");
  std::ofstream(target) << "old";
  const auto before = files_in(target.parent_path());
  EXPECT_THROW(write_file_atomically(target,
                                     [](std::ostream& out) {
                                       out << "partial";
                                       throw Error("stop");
                                     }),
               Error);
  std::ifstream in(target);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "old");
  EXPECT_EQ(files_in(target.parent_path()), before);
  fs::remove(target);
}

TEST(AtomicWrite, MissingFolderIsAClearError) {
  try {
    write_file_atomically("/nonexistent_damprig_dir/out.csv",
                          [](std::ostream& out) { out << "x"; });
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_damprig_dir/out.csv"), std::string::npos);
  }
}

// A writer killed during its write leaves .NAME.tmp.<pid>.<n>; the first write into that folder
// removes the temporaries of writers that are gone, and leaves those of a live writer alone.
TEST(AtomicWrite, StaleTemporariesOfDeadWritersAreRemoved) {
  const fs::path dir = fs::temp_directory_path() / "damprig_output_file_test_stale";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // a process id that no longer runs
  const fs::path stale = dir / (".out.csv.tmp." + std::to_string(child) + ".0");
  const fs::path live = dir / (".out.csv.tmp." + std::to_string(::getppid()) + ".0");
  const fs::path other = dir / (".other.csv.tmp." + std::to_string(child) + ".0");
  for (const auto& p : {stale, live, other}) std::ofstream(p) << "partial";
  write_file_atomically(dir / "out.csv", [](std::ostream& out) { out << "x\n"; });
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));    // the parent process is alive
  EXPECT_FALSE(fs::exists(other));  // any output's temporary, its writer gone
  EXPECT_TRUE(fs::exists(dir / "out.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace damprig
