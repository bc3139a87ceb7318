// Bad input, at random: the shipped case files mutated (values of other
// types or out of range, keys renamed, lines dropped or doubled, tables
// added, the text truncated or a character flipped). Every mutant must be
// either refused with a CaseError that names a key ('quoted') or the line of
// the file, or built and stepped (a RunError from a run that fails is honest
// too). Anything else (another exception, a crash, a hang under ctest's
// timeout) fails the test. Seeded: the same mutants every run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "mpe/case_file.hpp"
#include "mpe/error.hpp"
#include "mpe/solver.hpp"

using namespace mpe;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// One random mutation of a case file's text; `what` says which, for the report.
std::string mutate(const std::string& text, std::mt19937& rng, std::string& what) {
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  std::vector<std::string> lines = lines_of(text);
  const std::regex assignment(R"(^(\s*)([A-Za-z_][A-Za-z0-9_]*)(\s*=\s*)([^#]*?)(\s*(#.*)?)$)");
  std::vector<std::size_t> assignments;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (std::regex_match(lines[i], assignment)) assignments.push_back(i);
  static const std::vector<std::string> values{
      "0", "-1", "1e300", "-1e-300", "nan", "inf", "-inf", "\"text\"", "\"\"", "true",
      "[1, 2]", "[]", "{}", "{ a = 1 }", "1e-300", "0.5", "2", "1e4", "-1e4", "[\"a\"]"};
  switch (pick(7)) {
    case 0: case 1: {  // a value of another type, or out of range, or scaled
      const std::size_t i = assignments[pick(assignments.size())];
      std::smatch m;
      std::regex_match(lines[i], m, assignment);
      std::string v = values[pick(values.size())];
      if (pick(3) == 0)
        try {
          v = std::to_string(std::stod(m[4].str()) * (pick(2) ? 0.37 : 3.1));
        } catch (const std::exception&) {}
      what = "'" + m[2].str() + "' = " + v;
      lines[i] = m[1].str() + m[2].str() + m[3].str() + v;
      break;
    }
    case 2: {  // a key renamed
      const std::size_t i = assignments[pick(assignments.size())];
      std::smatch m;
      std::regex_match(lines[i], m, assignment);
      what = "'" + m[2].str() + "' renamed";
      lines[i] = m[1].str() + m[2].str() + "_x" + m[3].str() + m[4].str();
      break;
    }
    case 3: {  // a line dropped, or doubled (a duplicate key or table)
      const std::size_t i = pick(lines.size());
      what = (pick(2) ? "dropped: " : "doubled: ") + lines[i];
      if (what[0] == 'd' && what[1] == 'r') lines.erase(lines.begin() + static_cast<long>(i));
      else lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
      break;
    }
    case 4: {  // a table inserted
      static const std::vector<std::string> tables{"[scene]", "[[body]]", "[body]", "[stabiliser]",
                                                   "[[gauge]]", "[time.end]", "[nonsense]", "[[scene.wall]]"};
      const std::string t = tables[pick(tables.size())];
      what = "inserted " + t;
      lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), t);
      break;
    }
    case 5: {  // truncated
      const std::size_t at = pick(text.size());
      what = "truncated at byte " + std::to_string(at);
      return text.substr(0, at);
    }
    default: {  // a character replaced
      std::string s = text;
      const std::size_t at = pick(s.size());
      const char c = static_cast<char>(32 + pick(95));
      what = std::string("byte ") + std::to_string(at) + " -> '" + c + "'";
      s[at] = c;
      return s;
    }
  }
  return join(lines);
}

// A refusal names what it refuses: a 'quoted' key or value, or the line.
bool names_the_key(const std::string& message) {
  return std::regex_search(message, std::regex(R"('[^']+')")) ||
         std::regex_search(message, std::regex(R"(:\d+:\d+)"));
}

}  // namespace

TEST_CASE("mutated case files are refused with the key named, or run; nothing else happens", "[fuzz][case]") {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& e : fs::directory_iterator(MPE_SOURCE_DIR "/cases"))
    if (e.path().extension() == ".toml") {
      std::ifstream in(e.path());
      std::stringstream s;
      s << in.rdbuf();
      files.emplace_back(e.path().filename().string(), s.str());
    }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 10);
  std::mt19937 rng(20261222);
  int refused = 0, ran = 0, failed_runs = 0, too_large = 0;
  for (int k = 0; k < 300; ++k) {
    const auto& [name, text] = files[static_cast<std::size_t>(k) % files.size()];
    std::string what;
    const std::string mutant = mutate(text, rng, what);
    INFO(name << ", mutant " << k << ": " << what);
    try {
      Case c = parse_case(mutant, {}, name);
      c.base_dir = MPE_SOURCE_DIR "/cases";
      // A short run: no relaxation, a few steps. Scenes beyond 20,000
      // particles are only parsed (this harness's bound on time, not mpe's).
      c.settle_time = 0;
      double area = 0;
      for (const Rect& r : c.fluid) area += (r.x1 - r.x0) * (r.y1 - r.y0);
      if (!(area / (c.l0 * c.l0) < 2e4)) {
        ++too_large;
        continue;
      }
      Solver s(c);
      for (int step = 0; step < 3; ++step) s.step();
      ++ran;
    } catch (const CaseError& e) {
      INFO("refused: " << e.what());
      CHECK(names_the_key(e.what()));
      ++refused;
    } catch (const RunError& e) {
      ++failed_runs;
    } catch (const std::exception& e) {
      FAIL("not a CaseError or RunError: " << e.what());
    }
  }
  std::printf("fuzz: %d mutants refused, %d ran, %d runs failed, %d only parsed (over 20,000 particles)\n",
              refused, ran, failed_runs, too_large);
  CHECK(refused > 100);  // most mutations are bad input
  CHECK(ran > 20);       // and some (comments, valid values) are not
}
