// What the program logs through spdlog's default logger (the server's and the store's lines), kept
// in memory while a LogCapture lives, as "<level> <message>" lines ("warning store: …"); the
// previous default logger is put back by the destructor. Make it before the objects whose
// threads log (a Store) and let it outlive them: a thread that logs while the default logger is
// replaced may still be using the old one. The test links spdlog::spdlog.
#pragma once

#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pingpong::testing {

class LogCapture {
 public:
  explicit LogCapture(std::size_t kept = 4096)
      : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(kept)),
        logger_(std::make_shared<spdlog::logger>("log_capture", sink_)),
        previous_(spdlog::default_logger()) {
    sink_->set_pattern("%l %v");
    logger_->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger_);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  // The lines logged so far, oldest first (the last `kept`).
  std::vector<std::string> lines() const { return sink_->last_formatted(); }
  // How many of them contain `text`.
  std::size_t count(const std::string& text) const {
    const auto all = lines();
    return static_cast<std::size_t>(std::count_if(all.begin(), all.end(), [&](const auto& line) {
      return line.find(text) != std::string::npos;
    }));
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> logger_;
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace pingpong::testing
