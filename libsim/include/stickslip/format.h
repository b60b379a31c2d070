// stickslip/format.h — numbers as text, one way for the whole project.
//
// FormatNumber(x) is the shortest decimal text that reads back to exactly
// the same double (std::to_chars): "0.3", "1e-05", "5.048342206436556".
// Used for CSV cells, messages and reports alike, so a value quoted in an
// error message is the value in the file. Non-finite values are "nan",
// "inf" and "-inf".
#ifndef STICKSLIP_FORMAT_H_
#define STICKSLIP_FORMAT_H_

#include <string>

namespace stickslip {

// Shortest round-trip text of x.
std::string FormatNumber(double x);

// x rounded to `digits` significant digits (1..17), printf %g style without
// trailing zeros: for reports where the full value is noise ("0.707",
// "2.9e+03").
std::string FormatNumber(double x, int digits);

}  // namespace stickslip

#endif  // STICKSLIP_FORMAT_H_
