// quadtune check-certificate FILE: re-check a certificate's algebra without simulating.
#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "certify/certificate.h"
#include "cli/commands.h"

namespace quadtune::cli {

void AddCheckCertificateCommand(CLI::App& app, Context& ctx) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "check-certificate",
      "Re-check the algebra of a certificate.json (conditions, c0, c1, mu_0, position bound,\n"
      "verdict) from its recorded constants, gains and mode, without simulating. Exit code 0\n"
      "consistent and certified, 1 consistent and not certified, 2 malformed or inconsistent\n"
      "(the keys that do not match are named).");
  cmd->add_option("FILE", *file, "certificate.json written by quadtune verify")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->callback([&ctx, file] {
    ctx.action = [&ctx, file] {
      std::ifstream in(*file, std::ios::binary);
      if (!in) throw InputError(*file + ": cannot open the file");
      std::ostringstream ss;
      ss << in.rdbuf();
      const certify::CheckResult r = certify::CheckCertificateJson(ss.str());
      if (!r.consistent) {
        ctx.err << "quadtune check-certificate: " << *file << ": the algebra does not match:\n";
        for (const std::string& m : r.mismatches) ctx.err << "  " << m << "\n";
        return kExitBadInput;
      }
      ctx.out << *file << ": consistent; verdict " << r.verdict << "\n";
      return r.verdict == "certified" ? kExitOk : kExitNegative;
    };
  });
}

}  // namespace quadtune::cli
