// cli/errors.h — the two error channels of the job runner, and exit codes.
//
//   InputError:   the user's job file, data file or command line is wrong
//                 (exit code 2). The message names the field and the value
//                 and is printed as one line: "error: <where>: <message>".
//   RuntimeError: the input was fine but the run failed: a simulation that
//                 stopped early, an unwritable output directory (exit code 1).
//
// Broken internal preconditions are ordinary std::logic_error exceptions.
#ifndef STICKSLIP_CLI_ERRORS_H_
#define STICKSLIP_CLI_ERRORS_H_

#include <stdexcept>
#include <string>

namespace stickslip::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitRuntimeFailure = 1,
  kExitBadInput = 2,
};

class InputError : public std::runtime_error {
 public:
  // `location` is what the message is about ("configs/x.json",
  // "configs/x.json:3:15", "data/v.csv:12"); empty means "the job file" and
  // is filled in by whoever knows the file name.
  explicit InputError(const std::string& message, std::string location = "")
      : std::runtime_error(message), location_(std::move(location)) {}
  const std::string& location() const { return location_; }

 private:
  std::string location_;
};

class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError "<prefix><IsValid's message>" unless x.IsValid() (an
// options struct of the libraries).
template <typename T>
void Validate(const T& x, const std::string& prefix = "") {
  std::string error;
  if (!x.IsValid(&error)) throw InputError(prefix + error);
}

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_ERRORS_H_
