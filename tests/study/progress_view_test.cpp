// The sweep's progress as text: plain lines for logs, live status lines for a terminal (checked
// through a small terminal emulator that applies the carriage returns, newlines and ANSI cursor
// moves the view writes), nothing for --quiet.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "common/errors.hpp"
#include "study/progress_view.hpp"

using Catch::Contains;
using Catch::StartsWith;
using dem::study::ProgressMode;
using dem::study::ProgressSettings;
using dem::study::ProgressView;

namespace {

// What a terminal shows after receiving `text`: lines of characters; understands \r, \n,
// ESC[nA (cursor up n lines) and ESC[J (erase to the end of the screen). Anything else in an
// escape sequence fails the test.
class Screen {
 public:
  void feed(const std::string& text) {
    for (std::size_t k = 0; k < text.size(); ++k) {
      const char c = text[k];
      if (c == '\r') {
        col_ = 0;
      } else if (c == '\n') {
        ++row_;
        col_ = 0;
      } else if (c == '\033') {
        REQUIRE(k + 1 < text.size());
        REQUIRE(text[k + 1] == '[');
        std::size_t e = k + 2;
        int n = 0;
        bool digits = false;
        while (e < text.size() && std::isdigit(static_cast<unsigned char>(text[e]))) {
          n = 10 * n + (text[e] - '0');
          digits = true;
          ++e;
        }
        REQUIRE(e < text.size());
        if (text[e] == 'A') {
          row_ = std::max(0, row_ - (digits ? n : 1));
        } else if (text[e] == 'J') {
          if (static_cast<std::size_t>(row_) < lines_.size()) {
            lines_.resize(static_cast<std::size_t>(row_) + 1);
            lines_.back().resize(std::min(lines_.back().size(), static_cast<std::size_t>(col_)));
          }
        } else {
          FAIL("unexpected escape sequence ending in '" << text[e] << "'");
        }
        k = e;
      } else {
        while (lines_.size() <= static_cast<std::size_t>(row_)) lines_.emplace_back();
        std::string& line = lines_[static_cast<std::size_t>(row_)];
        if (line.size() <= static_cast<std::size_t>(col_)) line.resize(static_cast<std::size_t>(col_) + 1, ' ');
        line[static_cast<std::size_t>(col_++)] = c;
      }
    }
  }
  // The lines above the cursor (the cursor sits at the start of an empty line after a newline).
  std::vector<std::string> lines() const {
    std::vector<std::string> out(lines_.begin(), lines_.begin() + std::min<std::ptrdiff_t>(row_, lines_.size()));
    return out;
  }

 private:
  std::vector<std::string> lines_;
  int row_ = 0, col_ = 0;
};

ProgressSettings settings(ProgressMode mode, std::size_t total, int workers) {
  ProgressSettings s;
  s.mode = mode;
  s.total = total;
  s.workers = workers;
  return s;
}

std::size_t count_lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("plain progress: a line per run start and end, one per quarter at most every 30 s, a summary",
          "[study][progress]") {
  ProgressView v(settings(ProgressMode::plain, 2, 1));
  CHECK(v.started(0, "alpha=0% seed=1", "run 7, attempt 1, 1 thread", 0.003, 0.0) ==
        "study: [1/2] start alpha=0% seed=1 (run 7, attempt 1, 1 thread)\n");
  // A fifth of the way after 40 s: not yet a quarter.
  CHECK(v.progressed(0, 0.0006, 0.2e6, 3, 40).empty());
  // A third of the way after 50 s: a line, with an ETA that says it is a bound.
  const std::string p = v.progressed(0, 0.001, 0.25e6, 5, 50);
  CHECK_THAT(p, StartsWith("study: [1/2] alpha=0% seed=1 x=0.001 stress=0.25 MPa failures=5 | 0/2 done, ETA at most"));
  // Half way only 10 s later: too soon for another line.
  CHECK(v.progressed(0, 0.0015, 0.3e6, 9, 60).empty());
  CHECK(v.finished(0, "complete alpha=0% seed=1", 80, true, 80) ==
        "study: [1/2] complete alpha=0% seed=1 in 1m20s | 1/2 done, ETA 1m20s\n");
  CHECK(v.skipped(1, "already complete (run 8): alpha=20% seed=1", 81) ==
        "study: [2/2] already complete (run 8): alpha=20% seed=1\n");
  CHECK(v.closed(82) == "study: 2/2 runs done in 1m22s: 1 run here (1m20s each on average), 1 skipped\n");
  CHECK(v.note("late", 90).empty());  // nothing after the summary
}

TEST_CASE("live progress: one status line per worker rewritten in place, a line per finished run, a summary",
          "[study][progress]") {
  ProgressView v(settings(ProgressMode::live, 3, 2));
  Screen screen;
  screen.feed(v.started(0, "alpha=0% seed=1", "run 1", 0.003, 0.0));
  screen.feed(v.started(1, "alpha=20% seed=1", "run 2", 0.003, 0.1));
  auto lines = screen.lines();
  REQUIRE(lines.size() == 3);  // two workers and the sweep line, no permanent line for a start
  CHECK_THAT(lines[0], Contains("worker 1 [1/3] alpha=0% seed=1") && Contains("starting"));
  CHECK_THAT(lines[1], Contains("worker 2 [2/3] alpha=20% seed=1"));
  CHECK_THAT(lines[2], Contains("0/3 done, 2 running, 1 waiting"));

  // Progress redraws at most every redraw_s (0.5 s).
  const std::string first = v.progressed(0, 0.0015, 0.3e6, 12, 1.0);
  CHECK_THAT(first, StartsWith("\r\033[3A\033[J"));
  CHECK(v.progressed(0, 0.0016, 0.3e6, 13, 1.2).empty());
  screen.feed(first);
  lines = screen.lines();
  REQUIRE(lines.size() == 3);
  CHECK_THAT(lines[0], Contains("[#####.....]  50%") && Contains("x=0.0015 stress=0.3 MPa failures=12"));

  // Many updates later the screen still has three lines: rewritten, not appended.
  for (int k = 0; k < 50; ++k) screen.feed(v.progressed(1, 1e-5 * k, 0.1e6, k, 2.0 + k));
  CHECK(screen.lines().size() == 3);

  // A finished run leaves a permanent line above the status lines; the next run takes the free
  // worker line.
  screen.feed(v.finished(0, "complete alpha=0% seed=1", 60, true, 60));
  screen.feed(v.started(2, "alpha=0% seed=2", "run 3", 0.003, 60.5));
  lines = screen.lines();
  REQUIRE(lines.size() == 4);
  // ETA: (1 waiting + 0.84 of run 2 left) x 60 s mean / 2 workers
  CHECK(lines[0] == "study: [1/3] complete alpha=0% seed=1 in 1m00s | 1/3 done, ETA 55s");
  CHECK_THAT(lines[1], Contains("worker 1 [3/3] alpha=0% seed=2"));
  CHECK_THAT(lines[2], Contains("worker 2 [2/3] alpha=20% seed=1"));
  CHECK_THAT(lines[3], Contains("1/3 done, 2 running, 0 waiting"));

  screen.feed(v.note("warning: something", 61));
  screen.feed(v.finished(1, "complete alpha=20% seed=1", 62, true, 62));
  screen.feed(v.finished(2, "FAILED alpha=0% seed=2: boom", 3, false, 63.5));
  screen.feed(v.closed(64));
  lines = screen.lines();
  // At the end only the permanent lines and the summary stay.
  REQUIRE(lines.size() == 5);
  CHECK_THAT(lines[1], StartsWith("study: warning: something"));
  CHECK_THAT(lines[2], StartsWith("study: [2/3] complete alpha=20% seed=1 in 1m02s"));
  CHECK_THAT(lines[3], StartsWith("study: [3/3] FAILED alpha=0% seed=2: boom in 3s"));
  CHECK(lines[4] == "study: 3/3 runs done in 1m04s: 2 run here (1m01s each on average), 0 skipped, 1 not complete");
}

TEST_CASE("live status lines are cut to the terminal's width, so they never wrap", "[study][progress]") {
  ProgressSettings s = settings(ProgressMode::live, 1, 1);
  s.columns = 40;
  ProgressView v(s);
  Screen screen;
  screen.feed(v.started(0, "alpha=0% seed=1 friction=0.5 normal_stress=300000 a_long_field=1", "run 1", 1, 0));
  screen.feed(v.progressed(0, 0.5, 1e6, 100, 1));
  const auto lines = screen.lines();
  REQUIRE(lines.size() == 2);
  for (const auto& l : lines) CHECK(l.size() <= 39);
}

TEST_CASE("no progress: every event gives no text", "[study][progress]") {
  ProgressView v(settings(ProgressMode::none, 1, 1));
  std::string all = v.started(0, "a", "b", 1, 0) + v.progressed(0, 0.5, 1, 1, 100) + v.note("n", 1) +
                    v.finished(0, "complete a", 1, true, 2) + v.closed(3);
  CHECK(all.empty());
}

TEST_CASE("a sweep of many runs logs a bounded number of plain lines however many progress points", "[study][progress]") {
  ProgressView v(settings(ProgressMode::plain, 4, 2));
  std::string text;
  double t = 0;
  for (std::size_t run = 0; run < 4; ++run) {
    text += v.started(run, "run", "d", 1.0, t);
    for (int k = 1; k <= 1000; ++k) text += v.progressed(run, k / 1000.0, 1e5, k, t += 1.0);  // 1000 s per run
    text += v.finished(run, "complete run", 1000, true, t);
  }
  text += v.closed(t);
  // start, end and at most 4 quarter lines per run, and the summary
  CHECK(count_lines(text) <= 4 * 6 + 1);
  CHECK(count_lines(text) >= 4 * 2 + 1);
}

TEST_CASE("the progress option takes live, plain or none, and the default is live only on a real terminal", "[study][progress]") {
  CHECK(dem::study::parse_progress_mode("live") == ProgressMode::live);
  CHECK(dem::study::parse_progress_mode("plain") == ProgressMode::plain);
  CHECK(dem::study::parse_progress_mode("none") == ProgressMode::none);
  CHECK_THROWS_MATCHES(dem::study::parse_progress_mode("fancy"), dem::InputError,
                       Catch::Matchers::Message("--progress: unknown progress mode 'fancy' (allowed: live, plain, none)"));
  CHECK(dem::study::default_progress_mode(true, "xterm-256color") == ProgressMode::live);
  CHECK(dem::study::default_progress_mode(false, "xterm-256color") == ProgressMode::plain);
  CHECK(dem::study::default_progress_mode(true, "dumb") == ProgressMode::plain);
  CHECK(dem::study::default_progress_mode(true, nullptr) == ProgressMode::plain);
}
