// A small command-line parser for lpcal's subcommands: --name value, --name=value, --flag.
// Unknown flags and missing values are usage errors (exit code 2).
#ifndef LPCAL_TOOLS_ARGS_H_
#define LPCAL_TOOLS_ARGS_H_

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lpcal {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FlagSpec {
  std::string name;        // without "--"
  std::string value_name;  // empty: a boolean flag
  std::string help;
  std::string default_value;
};

class Args {
 public:
  Args(std::string command, std::string summary, std::vector<FlagSpec> specs);

  // Throws UsageError. Returns false if --help was given (help printed to stdout).
  bool Parse(int argc, char** argv);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::string Get(const std::string& name) const;  // value or default
  std::string Required(const std::string& name) const;
  int GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  bool Flag(const std::string& name) const { return Has(name); }
  std::string Help() const;

 private:
  const FlagSpec* Find(const std::string& name) const;
  std::string command_, summary_;
  std::vector<FlagSpec> specs_;
  std::map<std::string, std::string> values_;
};

}  // namespace lpcal

#endif  // LPCAL_TOOLS_ARGS_H_
