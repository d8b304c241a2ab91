#pragma once
// Number formatting and parsing, one way for the whole station (messages, files, the command
// line, the GUI): every refusal and every file prints numbers through these.
//   shortest(v)        the shortest text that reads back to exactly v ("0.1", "1e+300")
//   fixed(v, n)        n decimals ("0.050")
//   significant(v, n)  n significant digits, as std::ostream with precision n ("2.54", "1e+03")
//   format(f, ...)     printf-style, for tables and aligned columns
//   parseNumber(t, v)  the whole text is one finite number (a leading '+' allowed)
//   parseNumbers(t, v) numbers separated by spaces or tabs, each as parseNumber reads it
#include <string>
#include <vector>

namespace vrcm {

std::string shortest(double v);
std::string shortest(const std::vector<double>& v, char separator = ' ');
std::string fixed(double v, int decimals);
std::string significant(double v, int digits);

// printf-style; the compiler checks the arguments against the format (-Wformat).
std::string format(const char* printfFormat, ...) __attribute__((format(printf, 1, 2)));

bool parseNumber(const std::string& text, double& out);
bool parseNumbers(const std::string& text, std::vector<double>& out);

}  // namespace vrcm
