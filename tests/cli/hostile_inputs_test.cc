// Hostile input through the real command line. Each case is a job file (and
// data files, and a command line) made to break the program: numbers that
// overflow, nesting that would exhaust the stack, paths the system cannot
// look up, requests for more memory than exists, megabytes of text to echo.
// Every one must be refused as bad input (cli/SCHEMA.md): exit code 2, at
// most two short printable lines on stderr, nothing on stdout, no file left
// behind, within 10 s and 1 GB of address space. Crashes found by the fuzz
// targets (fuzz/) are kept here as cases too.
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

// A case: the job text, extra files, the command line (default: validate
// and run), and anything to prepare in the directory.
struct Hostile {
  std::string job;
  std::map<std::string, std::string> files;
  std::vector<std::string> commands = {"validate job.json", "run job.json",
                                       "run job.json --out res"};
  std::function<void(const fs::path&)> prepare;
};

// Longest stderr line accepted as "short": the CLI cuts messages at 600
// bytes (cli/message.h) plus the "…" it appends.
constexpr size_t kShortLine = 610;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define STICKSLIP_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define STICKSLIP_UNDER_SANITIZER 1
#endif
#endif

// The resource limits of the judged corpus: 10 s of wall time and 1 GB of
// address space. An ASan or TSan build reserves terabytes of shadow memory
// and runs several times slower, so its runs get no address-space limit and
// 60 s.
std::string Limits() {
#ifdef STICKSLIP_UNDER_SANITIZER
  return "timeout 60";
#else
  return "ulimit -v 1048576 && timeout 10";
#endif
}

std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(
           dir, fs::directory_options::skip_permission_denied)) {
    const std::string name = e.path().lexically_relative(dir).string();
    if (name == ".cli_stdout" || name == ".cli_stderr") continue;
    std::error_code ec;
    files[name] = e.is_regular_file(ec) && !e.is_symlink(ec) ? ReadFile(e.path()) : "";
  }
  return files;
}

void ExpectRefused(const Hostile& h) {
  ScratchDir dir("hostile");
  WriteFile(dir / "job.json", h.job);
  for (const auto& [name, text] : h.files) WriteFile(dir / name, text);
  if (h.prepare) h.prepare(dir.path());
  const std::map<std::string, std::string> before = Snapshot(dir.path());
  for (const std::string& args : h.commands) {
    SCOPED_TRACE(args);
    const CliResult r = RunCli(dir.path(), args, Limits() + " ");
    EXPECT_EQ(r.exit_code, 2) << r.err.substr(0, 2000);
    EXPECT_EQ(r.out, "");
    const std::vector<std::string> lines = Lines(r.err);
    EXPECT_GE(lines.size(), 1u);
    EXPECT_LE(lines.size(), 2u) << r.err.substr(0, 2000);
    for (const std::string& line : lines) {
      EXPECT_LE(line.size(), kShortLine) << line.substr(0, 300);
      EXPECT_EQ(line.rfind("error: ", 0), 0u) << line.substr(0, 300);
      for (unsigned char ch : line) EXPECT_GE(ch, 0x20) << "control byte in: " << line;
    }
    EXPECT_TRUE(Snapshot(dir.path()) == before) << "the run changed the directory";
  }
}

std::string Repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i) out += s;
  return out;
}

const char* const kCsvJob = R"({"job": "simulate", "t_a": 1,
  "voltage": {"type": "piecewise_linear", "csv": "v.csv"}})";

TEST(HostileInput, NumbersThatOverflowADouble) {
  for (const std::string& n : std::vector<std::string>{"1e999", "2.1e308", "-1e999",
                                                       "1" + std::string(400, '0')}) {
    SCOPED_TRACE(n);
    ExpectRefused({R"({"job": "simulate", "mu": )" + n + "}"});
  }
}

TEST(HostileInput, NumbersThatUnderflowOrAreOutOfScale) {
  for (const std::string v : {R"("mu": 1e-400)", R"("l": 1e308)", R"("t_a": 1e200)",
                              R"("j_m": 1e-310)", R"("solver": {"rtol": 1e-200})"}) {
    SCOPED_TRACE(v);
    ExpectRefused({R"({"job": "simulate", )" + v + "}"});
  }
}

TEST(HostileInput, DeepNesting) {
  const size_t n = 60000;
  ExpectRefused({Repeat("[", n) + Repeat("]", n)});
  ExpectRefused({R"({"job": "simulate", "mu": )" + Repeat("[", n) + Repeat("]", n) + "}"});
  ExpectRefused({Repeat(R"({"a":)", n) + "1" + Repeat("}", n)});
  ExpectRefused({R"({"job": "sweep", "sweep": {"grid": )" + Repeat("[", n) + "}}"});
}

TEST(HostileInput, DataPathsTheSystemCannotLookUp) {
  const std::string long_name(5000, 'a');
  ExpectRefused({R"({"job": "simulate", "voltage": {"type": "piecewise_linear", "csv": ")" +
                 long_name + R"("}})"});
  ExpectRefused({R"({"job": "identify", "trace": ")" + long_name + R"("})"});
  const auto loop = [](const fs::path& d) {
    fs::create_symlink("loop_b", d / "loop_a");
    fs::create_symlink("loop_a", d / "loop_b");
  };
  ExpectRefused({R"({"job": "simulate", "voltage": {"type": "piecewise_linear", "csv": "loop_a"}})",
                 {}, {"validate job.json", "run job.json"}, loop});
  ExpectRefused({R"({"job": "identify", "trace": "loop_a"})", {}, {"validate job.json"}, loop});
  // A directory and a device are not data files.
  ExpectRefused({R"({"job": "identify", "trace": "sub"})", {{"sub/x", ""}}});
  ExpectRefused({R"({"job": "identify", "trace": "/dev/zero"})"});
  ExpectRefused({R"({"job": "simulate", "voltage": {"type": "piecewise_linear", "csv": "/dev/null"}})"});
}

TEST(HostileInput, JobFilesThatAreNotFiles) {
  ExpectRefused({"{}", {}, {"validate /dev/zero", "run /dev/zero", "validate .", "run ."}});
  ExpectRefused({"{}", {}, {"validate missing.json", "run " + std::string(5000, 'j')}});
  ExpectRefused({"", {}, {"validate job.json", "run job.json"}});
  ExpectRefused({"[1, 2]"});
  ExpectRefused({"\"simulate\""});
}

TEST(HostileInput, RequestsForMorePointsOrRowsThanTheLimits) {
  // 10^8 grid points; 10^7 points of one axis; 10^6 x 2 grid.
  ExpectRefused({R"({"job": "sweep", "sweep": {"grid": [
      {"parameter": "mu", "start": 0, "stop": 1, "step": 1e-4},
      {"parameter": "v1", "start": 0, "stop": 1, "step": 1e-4}]}})"});
  ExpectRefused({R"({"job": "sweep", "sweep": {"parameter": "mu", "start": 0, "stop": 1, "step": 1e-7}})"});
  ExpectRefused({R"({"job": "sweep", "sweep": {"grid": [
      {"parameter": "mu", "start": 0, "stop": 1, "step": 1e-6},
      {"parameter": "v1", "values": [1, 2]}]}})"});
  ExpectRefused({R"({"job": "simulate", "output": {"sample_interval": 1e-6}})"});
  ExpectRefused({R"({"job": "synthesize", "synthesize": {"sample_rate": 1e6}})"});
  ExpectRefused({R"({"job": "optimize", "family": {"type": "sine"}, "budget": {"v_peak": 8},
      "search": {"max_evaluations": 1e9}})"});
  // 3.7e8 samples of the voltage per budget check (t_a 3000 s, 4 harmonics
  // up to 3000 rad/s): found by the job parser's fuzzer as a 60 s, 1.4 GB
  // validation.
  ExpectRefused({R"({"job": "optimize", "t_a": 3000, "budget": {"v_peak": 6},
      "family": {"type": "fourier", "harmonics": 4, "bounds": {"omega_v": [1, 3000]}}})"});
  // 41 harmonics up to 200 rad/s over 30 s: 2.5e6 samples, each a sum of 41
  // terms; the job parser's fuzzer timed out on it (73 s under ASan, 6.2 s
  // in a Release build).
  ExpectRefused({R"({"job": "optimize", "t_a": 30, "budget": {"v_peak": 8, "v_rms": 4.9},
      "family": {"type": "fourier", "harmonics": 41, "bounds": {"omega_v": [1, 200]}}})"});
  // An ensemble beyond 10^7 samples (the 10^8 the parser once took would
  // hold 900 MB of bookkeeping).
  ExpectRefused({R"({"job": "ensemble", "ensemble": {"samples": 100000000,
      "parameters": {"mu": {"distribution": "uniform", "lower": 0.5, "upper": 1.5}}}})"});
  // Stroboscopic samples: a 1 us period over 20 s of 30 s is 2 x 10^7 rows
  // of poincare.csv for one point; 10^4 points of 401 samples each (20 s
  // of the default 30 s after t_skip = t_a / 3, every 0.05 s).
  ExpectRefused({R"({"job": "sweep", "sweep": {"parameter": "mu", "values": [1],
      "poincare": {"period": 1e-6}}})"});
  ExpectRefused({R"({"job": "sweep", "sweep": {"parameter": "mu", "start": 0, "stop": 1,
      "step": 1e-4, "poincare": {"period": 0.05}}})"});
}

TEST(HostileInput, RequestsThatWouldRunForOrHoldGigabytes) {
  // A periodic table of period 1 ns (10^9 kinks over 1 s: 4 GB), inline and
  // from a CSV; 10^100 sensitivity samples; 2000 Fourier coefficients
  // (each v(t) a sum over all); a CSV header of 2000 columns (a 126 MB line
  // of empty fields held 2.9 GB); a growing horizon of 3 x 10^6 stages; 101
  // experiments; a D-optimal design sampled at 10 MHz; a synthesized record
  // that starts after it ends.
  ExpectRefused({R"({"job": "simulate", "t_a": 1, "voltage": {"type": "piecewise_linear",
      "times": [0, 1e-9], "values": [1, 5], "periodic": true}})"});
  ExpectRefused({R"({"job": "simulate", "t_a": 1, "voltage": {"type": "piecewise_linear",
      "csv": "v.csv", "periodic": true}})", {{"v.csv", "t,v\n0,1\n1e-9,2\n"}}});
  ExpectRefused({R"({"job": "simulate", "t_a": 1, "sensitivity": {"sample_interval": 1e-100}})"});
  ExpectRefused({R"({"job": "simulate", "voltage": {"type": "fourier", "v0": 4, "omega_v": 30,
      "a": [)" + Repeat("1e-6, ", 1999) + "0]}}"});
  ExpectRefused({kCsvJob, {{"v.csv", "t,v" + Repeat(",", 2000) + "\n0,1" + Repeat(",", 2000) + "\n"}}});
  const std::string trace = "t,current\n0,1\n0.5,1.1\n1,1.2\n1.5,1.1\n2,1\n";
  ExpectRefused({R"({"job": "identify", "trace": "t.csv", "fit": {"horizon_growth": 1.000001}})",
                 {{"t.csv", trace}}});
  // The same 1 ns table as an experiment's own voltage, with a record long
  // enough that the fit would run.
  std::string long_trace = "t,current\n";
  for (int i = 0; i < 40; ++i) long_trace += std::to_string(0.05 * i) + ",1\n";
  ExpectRefused({R"({"job": "identify", "experiments": [{"trace": "t.csv", "voltage":
      {"type": "piecewise_linear", "times": [0, 1e-9], "values": [1, 5], "periodic": true}}]})",
                 {{"t.csv", long_trace}}});
  std::string experiments = "[";
  for (int i = 0; i < 101; ++i) experiments += std::string(i ? ", " : "") + R"({"trace": "t.csv"})";
  ExpectRefused({R"({"job": "identify", "experiments": )" + experiments + "]}", {{"t.csv", trace}}});
  ExpectRefused({R"({"job": "optimize", "t_a": 1, "family": {"type": "sine"}, "budget": {"v_peak": 8},
      "objective": {"type": "d_optimal", "sample_rate": 1e7}})"});
  ExpectRefused({R"({"job": "synthesize", "t_a": 1, "synthesize": {"record_start": 1e100}})"});
}

TEST(HostileInput, ATraceTooShortForTheParametersTheFitAddsItself) {
  // 4 current samples: more than the 3 listed parameters, fewer than the 6
  // fitted (the current's offset and gain and the delay are added), which
  // the fit itself reported only when run (exit 1, a result written).
  ExpectRefused({R"({"job": "identify", "trace": "t.csv"})",
                 {{"t.csv", "t,current\n0,13\n0.001,13.1\n0.002,13.2\n0.003,13.2\n"}}});
}

TEST(HostileInput, MoreThreadsThanTheProcessCanStart) {
#ifdef STICKSLIP_UNDER_SANITIZER
  GTEST_SKIP() << "a sanitizer build runs without the address-space limit, where 4096 threads start";
#else
  // Each thread reserves a stack of RLIMIT_STACK (8 MiB by default; 32 MiB
  // when unlimited), so 1 GB of address space holds at most ~120 of them:
  // 4096 (the most --threads accepts) and a job's 1024 cannot start, and
  // OpenMP would end the process itself (exit 1, DIR.partial left). A run
  // of 4 threads, as many as any 2-core machine needs, still works there.
  const std::string sweep =
      R"({"job": "sweep", "t_a": 0.2, "sweep": {"parameter": "mu", "values": [0.5, 1, 2])";
  Hostile option{sweep + "}}"};
  option.commands = {"run job.json --threads 4096", "run job.json --out res --threads 4096"};
  ExpectRefused(option);
  Hostile field{sweep + R"(, "threads": 1024}})"};
  field.commands = {"run job.json", "run job.json --out res"};
  ExpectRefused(field);

  ScratchDir dir("threads");
  WriteFile(dir / "job.json", sweep + R"(, "threads": 1024}})");
  const CliResult refused = RunCli(dir.path(), "run job.json --out res", Limits() + " ");
  EXPECT_NE(refused.err.find("sweep.threads = 1024: this process can start only"), std::string::npos)
      << refused.err;
  const CliResult four = RunCli(dir.path(), "run job.json --out res --threads 4 -q", Limits() + " ");
  EXPECT_EQ(four.exit_code, 0) << four.err;
  EXPECT_TRUE(fs::exists(dir / "res/result.json"));
#endif
}

TEST(HostileInput, ANamedPipeNothingWritesTo) {
  // Opening it would block for ever; the reader waits 5 s for data.
  ExpectRefused({"{}", {}, {"validate pipe.json", "run pipe.json"},
                 [](const fs::path& d) { ASSERT_EQ(mkfifo((d / "pipe.json").c_str(), 0600), 0); }});
}

TEST(HostileInput, EnsembleAndBifurcationOptions) {
  const std::string head = R"({"job": "ensemble", "ensemble": {"samples": 10, )";
  for (const std::string e : {
           R"("parameters": {"mu": {"distribution": "uniform", "lower": 1e999, "upper": 2}})",
           R"("parameters": {"mu": {"distribution": "normal", "mean": 1, "sd": 1e-320}})",
           R"("parameters": {"mu": {"distribution": "uniform", "lower": [[[[1]]]], "upper": 2}})",
           R"("seed": 9.223372036854775807e18, "parameters": {})",
           R"("seed": 18446744073709551616, "parameters": {})",
           R"("threads": 1e300, "parameters": {})",
           R"("method": "qmc", "replicates": 9223372036854775808, "parameters": {})"}) {
    SCOPED_TRACE(e);
    ExpectRefused({head + e + "}}"});
  }
  ExpectRefused({head + R"("parameters": {"mu": {"distribution": "uniform", "lower": 0, "upper": 1}}},
      "output": {"quantiles": [0.5, 1e999]}})"});
  ExpectRefused({head + R"("parameters": {}}, "limits": {"max_steps": 1e19}})"});
  ExpectRefused({head + R"("parameters": {}}, "limits": {"wall_seconds": -1}})"});
  const std::string sweep = R"({"job": "sweep", "sweep": {"parameter": "mu", "values": [1], )";
  for (const std::string p : {R"("poincare": {"t_skip": 1e999})", R"("poincare": {"period": -1})",
                              R"("poincare": {"period": 1e-310})", R"("poincare": 1)",
                              R"("poincare": {"t_skip": 40})", R"("lyapunov": 1)",
                              R"("poincare": [[[[[[]]]]]])"}) {
    SCOPED_TRACE(p);
    ExpectRefused({sweep + p + "}}"});
  }
}

TEST(HostileInput, IntegersBeyondALong) {
  for (const std::string seed : {"9.223372036854775807e18", "9223372036854775808",
                                 "18446744073709551616", "-1", "1.5", "1e300"}) {
    SCOPED_TRACE(seed);
    ExpectRefused({R"({"job": "optimize", "family": {"type": "sine"}, "budget": {"v_peak": 8},
        "search": {"seed": )" + seed + "}}"});
    ExpectRefused({R"({"job": "synthesize", "synthesize": {"seed": )" + seed + "}}"});
    ExpectRefused({R"({"job": "simulate", "solver": {"max_steps": )" + seed + "}}"});
  }
}

TEST(HostileInput, HugeAndBinaryTextIsNotEchoed) {
  const std::string big(4 << 20, 'x');  // 4 MB, under the file limit
  ExpectRefused({R"({"job": ")" + big + R"("})"});
  ExpectRefused({R"({"job": "simulate", ")" + big + R"(": 1})"});
  ExpectRefused({R"({"job": "sweep", "sweep": {"parameter": ")" + big + R"(", "values": [1]}})"});
  ExpectRefused({R"({"job": "simulate", "solver": {"method": ")" + big + R"("}})"});
  ExpectRefused({std::string(20 << 20, ' ')});  // over the 16 MiB limit
  ExpectRefused({R"({"job": "a\u0000b\n\u001b[31m"})"});
  ExpectRefused({"{\"job\": \"simulate\", \"\xff\xfe\x01\": 1}"});
  ExpectRefused({kCsvJob, {{"v.csv", "t,\x01\x02\xff\xc0\n0,1\n1,2\n"}}});
  ExpectRefused({kCsvJob, {{"v.csv", "t,v\n0,1\n1," + big + "\n"}}});
  ExpectRefused({kCsvJob, {{"v.csv", "t," + big + "\n0,1\n"}}});
}

TEST(HostileInput, ByteOrderMarkAndStrictCsvNumbers) {
  // A mark before a header without the column: the message shows no raw bytes.
  ExpectRefused({kCsvJob, {{"v.csv", "\xEF\xBB\xBFtime,v\n0,1\n1,2\n"}}});
  for (const std::string bad : {"+-1", "-+1", "--1", "++1", "1e", "e5", ".", "0x10", "1,5",
                                "1e-400", "1e200", "infinity", "1 2"}) {
    SCOPED_TRACE(bad);
    ExpectRefused({kCsvJob, {{"v.csv", "t,v\n0,1\n1,\"" + bad + "\"\n"}}});
    ExpectRefused({kCsvJob, {{"v.csv", "t,v\n0,1\n1," + bad + "\n"}}});
  }
}

TEST(HostileInput, AnythingAfterANulByte) {
  ExpectRefused({std::string("{\"job\": \"simulate\"}\0{\"mu\": -1, garbage", 38)});
  ExpectRefused({std::string("{\"job\": \"simu\0late\"}", 20)});
}

TEST(HostileInput, ObjectsWithTooManyOrDuplicateKeys) {
  std::string many = R"({"job": "simulate")";
  for (int i = 0; i < 200000; ++i) many += ",\"k" + std::to_string(i) + "\":0";
  ExpectRefused({many + "}"});
  ExpectRefused({R"({"job": "simulate", "mu": 1, "mu": -1})"});
}

TEST(HostileInput, UserDirectoriesBesideTheResultAreNeverRemoved) {
  const std::string job = R"({"job": "simulate", "t_a": 0.1, "output": {"plot": false}})";
  for (const std::string side : {"res.partial", "res.old"}) {
    SCOPED_TRACE(side);
    ExpectRefused({job, {{side + "/mine.txt", "user data"}}, {"run job.json --out res"}});
    ExpectRefused({job, {{side, "a user file"}}, {"run job.json --out res"}});
  }
  ExpectRefused({job, {{"res/mine.txt", "user data"}}, {"run job.json --out res"}});
}

TEST(HostileInput, OutputPathsThatCannotBeResultDirectories) {
  const std::string job = R"({"job": "simulate", "t_a": 0.1, "output": {"plot": false}})";
  ExpectRefused({job, {{"afile", "x"}},
                 {"run job.json --out ''", "run job.json --out afile/sub", "run job.json --out afile",
                  "run job.json --out " + std::string(300, 'd'), "run job.json --out .",
                  "run job.json --out /"}});
}

TEST(HostileInput, OutputNamesTooLongBelowParentsStillToBeMade) {
  // A name the filesystem cannot hold (255 bytes on Linux; DIR.partial adds
  // 8) is refused before anything is made, also below a missing parent,
  // whose lookup alone says only "no such file": no parent directory stays.
  const std::string job = R"({"job": "simulate", "t_a": 0.1, "output": {"plot": false}})";
  ExpectRefused({job, {},
                 {"run job.json --out newparent/" + std::string(300, 'd'),
                  "run job.json --out newparent/deeper/" + std::string(300, 'd'),
                  "run job.json --out newparent/" + std::string(250, 'd'),
                  "run job.json --out " + std::string(250, 'd'),
                  "run job.json --out " + std::string(300, 'p') + "/res"}});
}

// Runs the CLI in `cwd` with its standard output sent to `stdout_path`
// (RunCli captures it in a file).
CliResult RunCliWithStdout(const fs::path& cwd, const std::string& args,
                           const std::string& stdout_path) {
  const fs::path err = cwd / ".cli_stderr";
  const std::string command = "cd '" + cwd.string() + "' && '" + STICKSLIP_CLI_PATH + "' " +
                              args + " > " + stdout_path + " 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadFile(err);
  fs::remove(err);
  return r;
}

TEST(HostileInput, StandardOutputThatCannotBeWrittenIsAFailure) {
  // What a command prints is its answer: lost to a full device, it is one
  // line on stderr and exit code 1 (the run's own result directory is still
  // committed); a command that printed nothing, or already failed on bad
  // input, keeps its code. The reason is the system's where it is still
  // known at exit (a stream flushed earlier has only its error flag).
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ScratchDir dir("stdout");
  WriteFile(dir / "job.json", R"({"job": "simulate", "t_a": 0.1, "output": {"plot": false}})");
  WriteFile(dir / "bad.json", R"({"job": "simulate", "mu": -1})");
  for (const std::string args : {"validate job.json", "params", "--help", "--version",
                                 "run job.json --out res"}) {
    SCOPED_TRACE(args);
    const CliResult r = RunCliWithStdout(dir.path(), args, "/dev/full");
    EXPECT_EQ(r.exit_code, 1);
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("error: cannot write to standard output", 0), 0u) << lines[0];
    if (args != "--version") {
      EXPECT_EQ(lines[0], "error: cannot write to standard output: No space left on device");
    }
  }
  EXPECT_TRUE(fs::exists(dir / "res/result.json"));
  EXPECT_FALSE(fs::exists(dir / "res.partial"));
  EXPECT_EQ(RunCliWithStdout(dir.path(), "run job.json --out res -q", "/dev/full").exit_code, 0);
  const CliResult bad = RunCliWithStdout(dir.path(), "validate bad.json", "/dev/full");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(Lines(bad.err).size(), 1u) << bad.err;
}

}  // namespace
}  // namespace stickslip::cli::testing
