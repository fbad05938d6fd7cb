// The docs check: every `doac COMMAND --flag ...` that README.md and
// docs/*.md show must name a command that exists and flags that appear in
// that command's --help, and every configuration key they name
// (`safety.max_speed_mps`, --set mission.orbit.standoff_m=13) must exist in
// the configuration schema. YAML blocks must pass the schema too.
//
// What counts as a doac command line: a line of a fenced or indented code
// block, or an inline code span, that contains `doac WORD` (also
// build/doac WORD). Code lines ending in a backslash continue on the next line.
#ifndef DOAC_TESTS_CLI_DOCS_CHECK_H_
#define DOAC_TESTS_CLI_DOCS_CHECK_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace doac::testing {

// What the docs say about one doac invocation.
struct DocCommand {
  std::string file;
  int line = 0;
  std::string command;             // "sim"
  std::vector<std::string> flags;  // "--scenario", "--set", ...
  std::vector<std::string> keys;   // configuration keys named by --set
};

struct DocKey {
  std::string file;
  int line = 0;
  std::string key;  // as written, e.g. "species.<name>.surfaces"
  // From a --set: surely meant as a key. Else (a code span such as
  // `camera.take_photo`, an ARSDK message) it counts as a key only when part
  // of it below the section exists or a key of that name is close.
  bool from_set = false;
};

struct DocScan {
  std::vector<DocCommand> commands;
  std::vector<DocKey> keys;
  std::vector<std::string> problems;  // YAML blocks that fail the schema: "file:line: ..."
};

// Splits the output of `doac --help-all` into each command's help text.
std::map<std::string, std::string> SplitHelpAll(const std::string& help_all);

// Extracts commands, keys and YAML-block problems from one Markdown text.
DocScan ScanMarkdown(const std::string& file, const std::string& text);

// `help(command)` returns the command's --help text, or "" when there is no
// such command. Returns one "file:line: ..." line per problem.
std::vector<std::string> CheckDocs(const std::vector<std::string>& files,
                                   const std::function<std::string(const std::string&)>& help);

}  // namespace doac::testing

#endif  // DOAC_TESTS_CLI_DOCS_CHECK_H_
