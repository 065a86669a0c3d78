// fires-bench-pen-parser: records the pen's byte stream from a tty, and measures the stream
// decoder's throughput on a recording against the link's own rate (230400 baud 8N1 = 23 KB/s).
//   fires-bench-pen-parser record --device /tmp/pen.tty --seconds 5 --out stream.bin
//   fires-bench-pen-parser parse --in stream.bin [--min-time 2] [--json]
// tools/bench/pen_parser/run.sh runs both against fires-pen-sim with 1 % corrupted packets.
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "fires/args/parse.hpp"
#include "fires/pen_driver/device.hpp"
#include "fires/pen_driver/packet_parser.hpp"

using namespace fires::pen_driver;
using Clock = std::chrono::steady_clock;

namespace {

int record(const std::string& device, double seconds, const std::string& out) {
  const DeviceOpen d = open_tty(device);
  if (d.status != DeviceOpen::Status::Ok) {
    std::cerr << "fires-bench-pen-parser: " << d.error << "\n";
    return 2;
  }
  const unsigned char start = '=', stop = ':';
  if (::write(d.fd, &start, 1) != 1) return 1;
  std::vector<std::uint8_t> data;
  std::uint8_t buf[4096];
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    pollfd p{d.fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t r = ::read(d.fd, buf, sizeof buf);
    if (r <= 0) break;
    data.insert(data.end(), buf, buf + r);
  }
  (void)!::write(d.fd, &stop, 1);
  ::close(d.fd);
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!f) {
      std::cerr << "fires-bench-pen-parser: cannot write " << out << "\n";
      return 1;
    }
  }
  std::filesystem::rename(tmp, out);
  std::cerr << "recorded " << data.size() << " bytes in " << seconds << " s to " << out << "\n";
  return data.empty() ? 1 : 0;
}

int parse(const std::string& in, double min_time, bool json) {
  std::ifstream f(in, std::ios::binary);
  if (!f) {
    std::cerr << "fires-bench-pen-parser: cannot read " << in << "\n";
    return 2;
  }
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.size() < 1000) {
    std::cerr << "fires-bench-pen-parser: " << in << " holds only " << data.size() << " bytes (record more)\n";
    return 2;
  }
  std::vector<Packet> out;
  out.reserve(1024);
  std::uint64_t bytes = 0, packets = 0, passes = 0;
  ParserStats first{};
  const auto t0 = Clock::now();
  double elapsed = 0;
  do {
    PacketParser p;
    for (std::size_t at = 0; at < data.size(); at += 4096) {  // the driver reads up to 4096 bytes
      out.clear();
      p.feed(data.data() + at, std::min<std::size_t>(4096, data.size() - at), out);
      packets += out.size();
    }
    p.flush(out);
    if (passes == 0) first = p.stats();
    bytes += data.size();
    ++passes;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (elapsed < min_time);
  const double mbps = static_cast<double>(bytes) / elapsed / 1e6;
  const double link = 230400.0 / 10 / 1e6;  // MB/s of 230400 baud 8N1
  const double packets_in_stream = static_cast<double>(first.imu_packets + first.button_packets);
  std::printf("%-28s %14s\n", "recording", in.c_str());
  std::printf("%-28s %14zu\n", "bytes", data.size());
  std::printf("%-28s %14.0f\n", "packets decoded per pass", packets_in_stream);
  std::printf("%-28s %14llu\n", "checksum errors per pass", static_cast<unsigned long long>(first.checksum_errors));
  std::printf("%-28s %14llu\n", "resyncs per pass", static_cast<unsigned long long>(first.resyncs));
  std::printf("%-28s %13.3f%%\n", "bytes discarded",
              100.0 * static_cast<double>(first.discarded_bytes) / static_cast<double>(data.size()));
  std::printf("%-28s %14.1f\n", "parser throughput, MB/s", mbps);
  std::printf("%-28s %14.4f\n", "link (230400 8N1), MB/s", link);
  std::printf("%-28s %14.0f\n", "headroom (parser / link)", mbps / link);
  std::printf("%-28s %14.1f\n", "packets per µs", static_cast<double>(packets) / elapsed / 1e6);
  if (json)
    std::printf(
        "{\"bytes\":%zu,\"passes\":%llu,\"seconds\":%.3f,\"mb_per_s\":%.2f,\"link_mb_per_s\":%.5f,\"headroom\":%.0f,"
        "\"packets_per_pass\":%.0f,\"checksum_errors\":%llu,\"resyncs\":%llu,\"discarded_bytes\":%llu}\n",
        data.size(), static_cast<unsigned long long>(passes), elapsed, mbps, link, mbps / link, packets_in_stream,
        static_cast<unsigned long long>(first.checksum_errors), static_cast<unsigned long long>(first.resyncs),
        static_cast<unsigned long long>(first.discarded_bytes));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Records the smart pen's byte stream and benchmarks the stream decoder against the link rate.",
               "fires-bench-pen-parser");
  app.require_subcommand(1);
  std::string device, out, in;
  double seconds = 5, min_time = 2;
  bool json = false;
  auto* rec = app.add_subcommand("record", "read the pen's tty (sends BT_START/BT_STOP) into a file");
  rec->add_option("--device", device, "tty of the pen or of fires-pen-sim")->required();
  rec->add_option("--seconds", seconds, "how long to record");
  rec->add_option("--out", out, "output file")->required();
  auto* par =
      app.add_subcommand("parse", "decode a recording repeatedly and report MB/s and the headroom over the link");
  par->add_option("--in", in, "recorded stream")->required();
  par->add_option("--min-time", min_time, "measure for at least this long (s)");
  par->add_flag("--json", json, "print a JSON summary as the last line");
  if (const int code = fires::args::parse(app, argc, argv); code >= 0) return code;
  if (*rec) return record(device, seconds, out);
  return parse(in, min_time, json);
}
