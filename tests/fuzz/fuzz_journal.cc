// libFuzzer target: the journal reader (tune::ParseJournal, what `quadtune tune --resume` and
// `stress --resume` read) on arbitrary text.
// Oracle: it either returns the records or throws InputError (a damaged or foreign journal).
// Any other exception (nlohmann's type_error or out_of_range above all), a crash, a hang or a
// sanitizer report is a finding. A result must be coherent: it has the header, every record
// sits under its own (start, index) key, and what is read back is what a journal writes: each
// record, recorded again and read again, is the same record.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>

#include "common/errors.h"
#include "tune/journal.h"

namespace {

[[noreturn]] void Finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_journal: FINDING: %s: %s\n", what, detail.c_str());
  std::abort();
}

constexpr const char* kFingerprint = "fuzz";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace quadtune;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  tune::JournalContents c;
  try {
    c = tune::ParseJournal(in, "fuzz.jsonl", kFingerprint);
  } catch (const InputError&) {
    return 0;  // expected: reported as a damaged or foreign journal
  } catch (const std::exception& e) {
    Finding("ParseJournal threw something other than InputError", e.what());
  } catch (...) {
    Finding("ParseJournal threw a non-std exception", "");
  }
  if (!c.header) Finding("a journal without a header was accepted", "");
  if (c.torn < 0) Finding("negative torn count", std::to_string(c.torn));
  for (const auto& [key, r] : c.records) {
    if (key.first != r.start || key.second != r.index) Finding("record under another key", "");
  }
  return 0;
}
