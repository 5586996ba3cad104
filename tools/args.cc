#include "tools/args.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace lpcal {

Args::Args(std::string command, std::string summary, std::vector<FlagSpec> specs)
    : command_(std::move(command)), summary_(std::move(summary)), specs_(std::move(specs)) {}

const FlagSpec* Args::Find(const std::string& name) const {
  for (const FlagSpec& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

bool Args::Parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(Help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "' (see --help)");
    a = a.substr(2);
    std::string value;
    bool has_value = false;
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
      has_value = true;
    }
    const FlagSpec* spec = Find(a);
    if (!spec)
      throw UsageError("unknown flag --" + a + " for 'lpcal " + command_ + "' (see --help)");
    if (spec->value_name.empty()) {
      if (has_value) throw UsageError("--" + a + " takes no value");
      values_[a] = "true";
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc) throw UsageError("--" + a + " needs a value (" + spec->value_name + ")");
      value = argv[++i];
    }
    values_[a] = value;
  }
  return true;
}

std::string Args::Get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const FlagSpec* spec = Find(name);
  return spec ? spec->default_value : "";
}

std::string Args::Required(const std::string& name) const {
  if (!Has(name))
    throw UsageError("--" + name + " is required (see 'lpcal " + command_ + " --help')");
  return Get(name);
}

int Args::GetInt(const std::string& name) const {
  const std::string v = Get(name);
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < -1000000000L || x > 1000000000L) {
    throw UsageError("--" + name + " must be a whole number, got '" + v + "'");
  }
  return static_cast<int>(x);
}

double Args::GetDouble(const std::string& name) const {
  const std::string v = Get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    throw UsageError("--" + name + " must be a number, got '" + v + "'");
  return x;
}

std::string Args::Help() const {
  std::ostringstream os;
  os << "usage: lpcal " << command_ << " [flags]\n\n" << summary_ << "\n\nflags:\n";
  for (const FlagSpec& s : specs_) {
    std::string left = "  --" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
    os << left;
    if (left.size() < 28)
      os << std::string(28 - left.size(), ' ');
    else
      os << "\n" << std::string(28, ' ');
    os << s.help;
    if (!s.default_value.empty()) os << " (default: " << s.default_value << ")";
    os << "\n";
  }
  os << "  --help                    this text\n";
  return os.str();
}

}  // namespace lpcal
