#include "cli/cli.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "certify/certificate.h"
#include "cluster/cluster.h"
#include "cli/commands.h"
#include "common/errors.h"
#include "report/report.h"
#include "tune/parallel.h"

namespace quadtune::cli {

int CheckedThreads(long long threads, bool zero_means_all) {
  const long long lo = zero_means_all ? 0 : 1;
  if (threads < lo || threads > kMaxThreads) {
    throw InputError("--threads: expected an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(kMaxThreads) + "]" + (zero_means_all ? " (0: all cores)" : "") +
                     ", got " + std::to_string(threads));
  }
  tune::LimitThreads(static_cast<int>(threads));  // every team the command starts
  return static_cast<int>(threads);
}

std::optional<std::uint64_t> ParseSeed(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const bool digits = std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), &end, 10) : 0;
  if (!digits || errno == ERANGE || end == nullptr || *end != '\0') {
    throw InputError("--seed: expected an integer in [0, 18446744073709551615], got '" + text + "'");
  }
  return static_cast<std::uint64_t>(v);
}

void TakeRunDirectory(std::optional<report::OutputDir>* dir, const std::string& path,
                      report::OutputPolicy policy) {
  // The command's first collective (cluster::FirstFailure): a rank whose input failed before it
  // takes part from RunCli's handler, so every rank learns who failed.
  if (cluster::IsWriter()) {
    try {
      dir->emplace(path, std::move(policy));
    } catch (...) {
      if (cluster::Size() > 1) (void)cluster::FirstFailure(true);
      throw;
    }
  }
  const int failed = cluster::FirstFailure(false);
  if (failed == 0) throw ReportedByAnotherRank(path + ": rank 0 of the MPI job refused the output directory");
  if (failed > 0) {
    throw ReportedByAnotherRank("rank " + std::to_string(failed) +
                            " of the MPI job could not start (its message is above)");
  }
}

problem::Problem LoadProblemWithGains(const std::string& problem_file,
                                      const std::string& gains_file) {
  problem::Problem p = problem::LoadProblemFile(problem_file);
  if (!gains_file.empty()) p.controller = problem::LoadGainsFile(gains_file);
  return p;
}

namespace {

/// A message that reaches the stream in one write: in an MPI job every rank's stderr is
/// forwarded by the launcher to one terminal, and pieces written apart can interleave with
/// another rank's message.
struct OneWrite {
  explicit OneWrite(std::string t) : text(std::move(t)) {}
  std::string text;
};
std::ostream& operator<<(std::ostream& os, const OneWrite& m) {
  os.write(m.text.data(), static_cast<std::streamsize>(m.text.size()));
  return os.flush();
}
// lyapunov.csv: V_T(t) and ||p - p_r||(t) of every refutation run, for the report's V_T figure.
// A run keeps at most kLyapunovRows rows: each bucket of consecutive samples gives its first
// time and its largest V_T and error, so the plotted curve never hides a peak.
constexpr std::size_t kLyapunovRows = 2000;

// 9 significant digits: plot data, not a round trip (certificate.json holds the exact values).
std::string FormatShortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The placeholder of an option's value in a synopsis: FILE, DIR for the existence checks
// ("TEXT:FILE"), else the type (TEXT, INT).
std::string ValueName(const CLI::Option& opt) {
  const std::string type = opt.get_type_name();
  const std::size_t colon = type.find(':');
  std::string name = colon == std::string::npos ? type : type.substr(colon + 1);
  name = name.substr(0, name.find_first_of(" ="));
  return name.empty() ? "VALUE" : name;
}

// "Commands and their options": one synopsis per subcommand, made from the options the
// subcommands really have (so it cannot go stale), wrapped at kHelpWidth columns.
constexpr std::size_t kHelpWidth = 100;

std::string CommandSynopses(const CLI::App& app) {
  std::string text =
      "\nCommands and their options ('quadtune COMMAND --help' explains each option):\n";
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    std::vector<std::string> words;
    for (const CLI::Option* opt : sub->get_options()) {
      if (opt == sub->get_help_ptr() || opt->get_group().empty()) continue;
      if (opt->get_positional()) {
        const std::string name = opt->get_name(true);
        words.push_back(opt->get_required() ? name : "[" + name + "]");
      } else {
        std::string name = opt->get_name();  // the long name when there is one
        if (opt->get_expected_min() > 0) name += " " + ValueName(*opt);
        words.push_back("[" + name + "]");
      }
    }
    // Positionals first, as they are typed in the README's synopses.
    std::stable_partition(words.begin(), words.end(),
                          [](const std::string& w) { return w.front() != '['; });
    const std::string head = "  quadtune " + sub->get_name();
    std::string line = head;
    for (const std::string& w : words) {
      if (line.size() + 1 + w.size() > kHelpWidth && line.size() > head.size()) {
        text += line + "\n";
        line = std::string(head.size(), ' ');
      }
      line += " " + w;
    }
    text += line + "\n";
  }
  text.pop_back();  // CLI11 ends the footer with its own newline
  return text;
}

// The first word of `argv` after the top-level flags when it is not a subcommand (CLI11 would
// only say "A subcommand is required"); empty otherwise, and at anything else starting with '-'
// (CLI11's own message names that).
std::string UnknownCommand(const CLI::App& app, int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (!word.empty() && word[0] == '-') {
      if (app.get_option_no_throw(word) == nullptr) return "";
      continue;  // --help, --version, --help-all: they take no values
    }
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->check_name(word)) return "";
    }
    return word;
  }
  return "";
}

std::string CommandNames(const CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return names;
}

}  // namespace

std::string LyapunovCsv(const certify::Certificate& cert) {
  std::string out = "# V_T(t) along the refutation runs of the certificate; mu_0 = " +
                    FormatShortest(cert.theorem.mu_0) +
                    ", mu_2 = " + FormatShortest(cert.constants.mu_2) + "\n";
  out += "scenario,t_s,V_T,e_p_m\n";
  for (const certify::RunRecord& r : cert.runs) {
    const std::size_t n = std::min({r.t.size(), r.V_T.size(), r.e_p.size()});
    const std::size_t bucket = std::max<std::size_t>(1, (n + kLyapunovRows - 1) / kLyapunovRows);
    for (std::size_t i = 0; i < n; i += bucket) {
      double v = r.V_T[i], e = r.e_p[i];
      for (std::size_t k = i; k < std::min(n, i + bucket); ++k) {
        v = std::max(v, r.V_T[k]);
        e = std::max(e, r.e_p[k]);
      }
      out += r.scenario + "," + FormatShortest(r.t[i]) + "," + FormatShortest(v) + "," +
             FormatShortest(e) + "\n";
    }
  }
  return out;
}

void AddNoReportFlag(CLI::App* cmd, bool* no_report) {
  cmd->add_flag("--no-report", *no_report,
                "Do not write report.html / report.md / report.json at the end (quadtune report "
                "DIR writes them later)");
}

std::string DefaultOutDir(const std::string& problem_name, const std::string& command) {
  return "out/" + problem_name + "/" + command;  // names are safe file names (load.cc CheckName)
}

void AddForceFlag(CLI::App* cmd, bool* force) {
  cmd->add_flag("--force", *force,
                "Replace the files of an earlier run in --out (without it, a directory that holds "
                "this command's results is refused)");
}

bool WriteReportAfterRun(const std::string& run_dir, bool no_report, Context& ctx) {
  if (no_report) return true;
  try {
    report::ReportContext rc;
    rc.command_line = ctx.command_line;
    const report::ReportResult r = report::WriteRunReport(run_dir, rc);
    ctx.out << "report: " << r.files.at(0) << " (" << r.verdict << ")\n";
    return true;
  } catch (const std::exception& e) {
    ctx.err << "quadtune: the results in " << run_dir
            << " are complete, but the report was not written:\n"
            << e.what() << "\nWrite it later with: quadtune report " << run_dir << "\n";
    return false;
  }
}

int RunCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "quadtune " QUADTUNE_VERSION
      ": tune and certify the gains of the DOB-DSC quadrotor controller of Ha & Park.\n"
      "A problem file (YAML, see problems/) gives the airframe, the controller and its gains,\n"
      "the simulation settings and the scenarios (reference, disturbances, noise, initial state).\n"
      "Exit codes: 0 success, 1 negative answer (verify: not certified; tune: no feasible point),\n"
      "2 bad input or failure."};
  app.set_version_flag("--version", QUADTUNE_VERSION);
  app.require_subcommand(1);
  // In an MPI job only rank 0 prints: the others run the same code on the same inputs, so their
  // messages would be copies (cluster.h). A failure of their own ends the job with its message
  // (cluster::AbortJob).
  std::ostringstream follower_out, follower_err;
  const bool writer = cluster::IsWriter();
  Context ctx{writer ? out : follower_out, writer ? err : follower_err, nullptr, ""};
  for (int i = 0; i < argc; ++i) ctx.command_line += (i ? " " : "") + std::string(argv[i]);
  AddSimulateCommand(app, ctx);
  AddVerifyCommand(app, ctx);
  AddCheckCertificateCommand(app, ctx);
  AddCertifyMapCommand(app, ctx);
  AddCheckCommand(app, ctx);
  AddInitCommand(app, ctx);
  AddParetoCommand(app, ctx);
  AddTuneCommand(app, ctx);
  AddStressCommand(app, ctx);
  AddGuaranteeCommand(app, ctx);
  AddEvaluateCommand(app, ctx);
  AddReportCommand(app, ctx);
  AddReproduceCommand(app, ctx);
  // The synopses read the subcommands, hence after them (a subcommand copies its parent's footer
  // text when it is made, never its footer callback: this one stays the top level's).
  app.footer([&app] { return CommandSynopses(app); });
  app.set_help_all_flag("--help-all", "Print this help message and every command's own, and exit");
  // What the command line ended in, when it ends the run (help, version, a parse error).
  std::optional<int> parsed_to;
  std::string parse_error;
  if (const std::string unknown = UnknownCommand(app, argc, argv); !unknown.empty()) {
    parse_error = "quadtune: unknown command '" + unknown + "'; valid commands are: " +
                  CommandNames(app) + "\nRun 'quadtune --help' for usage.\n";
    parsed_to = kExitBadInput;
  } else {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      ctx.out << app.help();
      parsed_to = kExitOk;
    } catch (const CLI::CallForAllHelp& e) {
      ctx.out << app.help("", CLI::AppFormatMode::All);
      parsed_to = kExitOk;
    } catch (const CLI::CallForVersion& e) {
      ctx.out << "quadtune " << QUADTUNE_VERSION << "\n";
      parsed_to = kExitOk;
    } catch (const CLI::ParseError& e) {
      // Subcommand help (--help after a subcommand) is also a ParseError with exit code 0.
      if (e.get_exit_code() == 0) {
        std::ostringstream help;
        app.exit(e, help, help);
        ctx.out << help.str();
        parsed_to = kExitOk;
      } else {
        parse_error = std::string("quadtune: ") + e.what() + "\nRun 'quadtune --help' for usage.\n";
        parsed_to = kExitBadInput;
      }
    }
  }
  // In an MPI job the ranks first agree that each parsed its command line (a file that one
  // node cannot see fails there alone): otherwise some would start work that others never join.
  if (cluster::Size() > 1) {
    const bool bad = parsed_to.has_value() && *parsed_to != kExitOk;
    const int failed = cluster::FirstFailure(parsed_to.has_value());
    if (failed >= 0) {
      if (bad && (writer || failed != 0)) {
        (writer ? ctx.err : err) << OneWrite((writer ? "" : "quadtune (rank " + std::to_string(cluster::Rank()) + "): ") +
                                             parse_error);
      } else if (writer && !parsed_to) {
        ctx.err << OneWrite("quadtune: rank " + std::to_string(failed) +
                            " of the MPI job could not read its command line (its message is above)\n");
      }
      return parsed_to.value_or(kExitBadInput);
    }
  } else if (parsed_to) {
    ctx.err << parse_error;
    return *parsed_to;
  }
  if (cluster::Size() > 1 && !ctx.distributed) {
    if (!writer) return kExitOk;
    ctx.err << "quadtune: this command runs on rank 0 alone; the other " << cluster::Size() - 1
            << " ranks of the MPI job have nothing to do (distributed: guarantee, tune, "
               "stress, verify of Theorem 1; docs/cluster.md)\n";
    cluster::GoSolo();  // rank 0 goes on as a job of one: no collective waits for the others
  }
  const bool job = cluster::Size() > 1;
  const long long started = cluster::Collectives();  // the command's own collectives come next
  // An error on another rank than 0 is printed there when it is that rank's own: before the
  // job's first collective, only if rank 0 did not fail too (the same bad input fails every
  // rank, and rank 0 says it once); after it, always (rank 0 cannot know it).
  auto report = [&](const std::string& text) {
    bool own = true;
    if (job && cluster::Collectives() == started) own = cluster::FirstFailure(true) != 0;
    if (writer) {
      ctx.err << OneWrite(text);
    } else if (own) {
      err << OneWrite("quadtune (rank " + std::to_string(cluster::Rank()) + "): " + text);
    }
  };
  try {
    return ctx.action ? ctx.action() : kExitBadInput;
  } catch (const ReportedByAnotherRank& e) {
    if (writer) ctx.err << OneWrite(std::string("quadtune: error:\n") + e.what() + "\n");
    return kExitBadInput;
  } catch (const InputError& e) {
    report(std::string("quadtune: error:\n") + e.what() + "\n");
    return kExitBadInput;
  } catch (const std::exception& e) {
    report(std::string("quadtune: internal error: ") + e.what() + "\n");
    return kExitBadInput;
  }
}

}  // namespace quadtune::cli
