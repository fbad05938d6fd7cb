#include "tests/cli/docs_check.h"

#include <map>
#include <regex>
#include <set>

#include "core/atomic_file.h"
#include "core/closest_name.h"
#include "core/config_schema.h"
#include "core/error.h"

namespace doac::testing {
namespace {

const std::regex& CommandRe() {
  static const std::regex re(R"((?:^|[\s/`(])doac ([a-z][a-z0-9-]*))");
  return re;
}

const std::regex& FlagRe() {
  static const std::regex re(R"((?:^|[\s\[(|])(--[a-z][a-z0-9-]*))");
  return re;
}

// The configuration's top-level sections (camera, mission, ...).
const std::vector<std::string>& TopSections() {
  static const std::vector<std::string> out = [] {
    std::vector<std::string> v;
    for (const ConfigSection& s : ConfigSections()) {
      if (s.path.find('.') == std::string::npos) v.push_back(s.path);
    }
    return v;
  }();
  return out;
}

const std::regex& KeyRe() {
  static const std::regex re = [] {
    std::string alt;
    for (const std::string& s : TopSections()) alt += (alt.empty() ? "" : "|") + s;
    return std::regex("^((?:" + alt + R"()(?:\.[A-Za-z0-9_<>*\[\]-]+)+)(?:$|[=: ]))");
  }();
  return re;
}

bool LooksLikeFile(const std::string& key) {
  static const std::set<std::string> kExt = {"csv", "json", "jsonl", "md",  "yaml", "yml",
                                             "png", "jpg",  "html",  "txt", "h",    "cc",
                                             "py",  "sh",   "pth",   "pt",  "bin",  "log"};
  const size_t dot = key.rfind('.');
  return dot != std::string::npos && kExt.count(key.substr(dot + 1)) > 0;
}

// Every `doac WORD ...` in `text`; each one's flags run to the next one. A
// WORD followed by ':' is a log line's prefix ("doac ui: http://..."), not a
// command.
void AddCommand(const std::string& file, int line, const std::string& text, DocScan* out) {
  std::vector<std::pair<size_t, std::smatch>> heads;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), CommandRe());
       it != std::sregex_iterator(); ++it) {
    heads.push_back({static_cast<size_t>(it->position(0)), *it});
  }
  for (size_t i = 0; i < heads.size(); ++i) {
    const std::smatch& m = heads[i].second;
    const size_t word_end = static_cast<size_t>(m.position(1) + m.length(1));
    if (word_end < text.size() && text[word_end] == ':') continue;
    const size_t end = i + 1 < heads.size() ? heads[i + 1].first : text.size();
    const std::string rest = text.substr(word_end, end - word_end);
    DocCommand c;
    c.file = file;
    c.line = line;
    c.command = m[1];
    for (auto f = std::sregex_iterator(rest.begin(), rest.end(), FlagRe());
         f != std::sregex_iterator(); ++f) {
      c.flags.push_back((*f)[1]);
    }
    static const std::regex set_re(R"(--set[ =]([A-Za-z0-9_.<>*\[\]-]+)=)");
    for (auto k = std::sregex_iterator(rest.begin(), rest.end(), set_re);
         k != std::sregex_iterator(); ++k) {
      c.keys.push_back((*k)[1]);
    }
    out->commands.push_back(c);
  }
}

std::string StripComment(const std::string& line) {
  // A shell comment: " #" outside quotes (good enough for docs).
  const size_t p = line.find(" #");
  return p == std::string::npos ? line : line.substr(0, p);
}

// The key as the schema spells it: <name> -> any name, [N] -> [], trailing .* dropped.
std::string Normalise(std::string key) {
  key = std::regex_replace(key, std::regex(R"(<[^>]*>)"), "name");
  key = std::regex_replace(key, std::regex(R"(\[[0-9]*\])"), "[]");
  if (key.size() > 2 && key.compare(key.size() - 2, 2, ".*") == 0) key.resize(key.size() - 2);
  return key;
}

// Keys whose first part is neither a section nor close to one are
// placeholders (`--set key.path=value`, `--set k=v`).
bool Placeholder(const std::string& written) {
  const std::vector<std::string>& kSections = TopSections();
  const std::string first = written.substr(0, written.find('.'));
  for (const std::string& s : kSections) {
    if (s == first) return false;
  }
  return ClosestName(first, kSections).empty();
}

bool KnownKey(const std::string& written) {
  if (Placeholder(written)) return true;
  const std::string k = Normalise(written);
  if (IsConfigPath(k)) return true;
  if (k.size() > 2 && k.compare(k.size() - 2, 2, "[]") == 0)
    return IsConfigPath(k.substr(0, k.size() - 2));
  return false;
}

// A dotted name in a code span that is not a key: a misspelt key when a part
// of it below its section exists (mission.orbit.standof_m) or a key is close
// to it (safety.max_sped_mps); else some other dotted name (camera.take_photo).
bool MeantAsKey(const std::string& written) {
  const std::string k = Normalise(written);
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t dot = k.find('.', start);
    parts.push_back(k.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  std::string prefix = parts[0];
  for (size_t i = 1; i + 1 < parts.size(); ++i) {
    prefix += "." + parts[i];
    if (IsConfigPath(prefix)) return true;
  }
  std::vector<std::string> known;
  for (const ConfigKey& c : ConfigKeys()) known.push_back(c.path);
  for (const ConfigSection& s : ConfigSections()) known.push_back(s.path);
  return !ClosestName(k, known).empty();
}

}  // namespace

std::map<std::string, std::string> SplitHelpAll(const std::string& help_all) {
  // After "Subcommands:", each command's help starts with its name alone on
  // an unindented line; its other lines are indented.
  std::map<std::string, std::string> out;
  const size_t start = help_all.find("\nSubcommands:\n");
  if (start == std::string::npos) return out;
  std::string current;
  size_t pos = start + 14;
  while (pos < help_all.size()) {
    size_t nl = help_all.find('\n', pos);
    if (nl == std::string::npos) nl = help_all.size();
    const std::string line = help_all.substr(pos, nl - pos);
    if (!line.empty() && line[0] != ' ') {
      current = line;
    } else if (!current.empty()) {
      out[current] += line + "\n";
    }
    pos = nl + 1;
  }
  return out;
}

DocScan ScanMarkdown(const std::string& file, const std::string& text) {
  DocScan out;
  std::vector<std::string> lines;
  {
    size_t start = 0;
    while (start <= text.size()) {
      const size_t nl = text.find('\n', start);
      lines.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
  }
  bool fenced = false;
  std::string fence_info, yaml;
  int yaml_line = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& raw = lines[i];
    const int lineno = static_cast<int>(i) + 1;
    const size_t ind = raw.find_first_not_of(' ');
    const std::string trimmed = ind == std::string::npos ? "" : raw.substr(ind);
    if (trimmed.rfind("```", 0) == 0) {
      if (!fenced) {
        fenced = true;
        fence_info = trimmed.substr(3);
        yaml.clear();
        yaml_line = lineno + 1;
      } else {
        fenced = false;
        if (fence_info == "yaml" || fence_info == "yml") {
          try {
            CheckConfigLayer(ParseConfigText(yaml, file), "");
          } catch (const Error& e) {
            out.problems.push_back(file + ":" + std::to_string(yaml_line) +
                                   ": YAML block: " + e.what());
          }
        }
      }
      continue;
    }
    if (fenced && (fence_info == "yaml" || fence_info == "yml")) {
      yaml += raw + "\n";
      continue;
    }
    const bool code = fenced || (ind != std::string::npos && ind >= 4);
    if (code) {
      std::string joined = StripComment(raw);
      size_t j = i;
      while (!joined.empty() && joined.back() == '\\' && j + 1 < lines.size()) {
        joined.pop_back();
        joined += " " + StripComment(lines[++j]);
      }
      AddCommand(file, lineno, joined, &out);
      i = j;
      continue;
    }
    // Inline code spans.
    for (size_t b = raw.find('`'); b != std::string::npos;) {
      const size_t e = raw.find('`', b + 1);
      if (e == std::string::npos) break;
      const std::string span = raw.substr(b + 1, e - b - 1);
      AddCommand(file, lineno, span, &out);
      std::smatch m;
      if (std::regex_search(span, m, KeyRe()) && !LooksLikeFile(m[1])) {
        out.keys.push_back({file, lineno, m[1]});
      }
      static const std::regex set_re(R"(--set[ =]([A-Za-z0-9_.<>*\[\]-]+)=)");
      if (span.find("doac ") == std::string::npos && std::regex_search(span, m, set_re)) {
        out.keys.push_back({file, lineno, m[1], true});
      }
      b = raw.find('`', e + 1);
    }
  }
  return out;
}

std::vector<std::string> CheckDocs(const std::vector<std::string>& files,
                                   const std::function<std::string(const std::string&)>& help) {
  std::vector<std::string> problems;
  std::map<std::string, std::string> helps;
  for (const std::string& file : files) {
    const DocScan scan = ScanMarkdown(file, ReadFile(file));
    problems.insert(problems.end(), scan.problems.begin(), scan.problems.end());
    for (const DocCommand& c : scan.commands) {
      const std::string where = c.file + ":" + std::to_string(c.line) + ": ";
      if (!helps.count(c.command)) helps[c.command] = help(c.command);
      const std::string& h = helps[c.command];
      if (h.empty()) {
        problems.push_back(where + "doac " + c.command + ": no such command");
        continue;
      }
      for (const std::string& f : c.flags) {
        if (f == "--help" || f == "--version") continue;
        const std::regex word("(^|[^a-z0-9-])" + f + "([^a-z0-9-]|$)");
        if (!std::regex_search(h, word)) {
          problems.push_back(where + "doac " + c.command + ": no flag " + f + " (not in doac " +
                             c.command + " --help)");
        }
      }
      for (const std::string& k : c.keys) {
        if (!KnownKey(k)) problems.push_back(where + "--set " + k + ": no such configuration key");
      }
    }
    for (const DocKey& k : scan.keys) {
      if (!KnownKey(k.key) && (k.from_set || MeantAsKey(k.key))) {
        problems.push_back(k.file + ":" + std::to_string(k.line) + ": " + k.key +
                           ": no such configuration key");
      }
    }
  }
  return problems;
}

}  // namespace doac::testing
