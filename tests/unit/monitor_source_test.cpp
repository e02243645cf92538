// The monitor's line sources: a followed file (appends, truncation,
// rotation), a descriptor, a TCP listener; and the alert runner.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "lyapcert/error.h"
#include "monitor/alert.h"
#include "monitor/source.h"
#include "support/temp_dir.h"

namespace lyapcert::monitor {
namespace {

using Event = LineSource::Event;
// Bounds on waiting loops (events, not durations, are asserted).
constexpr int kWaitMs = 50;
constexpr int kMaxTries = 200;

// Every directory of this binary carries its name.
class TempDir : public testing::TempDir {
 public:
  TempDir() : testing::TempDir("lyapcert_monitor_source") {}
};

void Append(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::app | std::ios::binary);
  out << text;
}

// Next event that is not kIdle.
Event NextEvent(LineSource& source, std::string* line) {
  for (int i = 0; i < kMaxTries; ++i) {
    const Event event = source.Next(line, kWaitMs);
    if (event != Event::kIdle) return event;
  }
  return Event::kIdle;
}

std::vector<std::string> Lines(LineSource& source, std::size_t count) {
  std::vector<std::string> lines;
  std::string line;
  while (lines.size() < count && NextEvent(source, &line) == Event::kLine) lines.push_back(line);
  return lines;
}

TEST(MonitorFileSource, ReadsAFinishedFileToItsEndIncludingAnUnterminatedLastLine) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  Append(path, "time,x\n0,1\r\n1,2");
  auto source = OpenFileSource(path, /*follow=*/false);
  std::string line;
  ASSERT_EQ(source->Next(&line, kWaitMs), Event::kLine);
  EXPECT_EQ(line, "time,x");
  EXPECT_TRUE(source->Backlog());
  ASSERT_EQ(source->Next(&line, kWaitMs), Event::kLine);
  EXPECT_EQ(line, "0,1\r");  // the parser drops the '\r'
  ASSERT_EQ(source->Next(&line, kWaitMs), Event::kLine);
  EXPECT_EQ(line, "1,2");
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kEnd);
}

TEST(MonitorFileSource, FollowsAppendsAndWaitsForTheRestOfAHalfWrittenLine) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  Append(path, "time,x\n0,1\n");
  auto source = OpenFileSource(path, /*follow=*/true);
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"time,x", "0,1"}));
  std::string line;
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kIdle);
  Append(path, "1,");
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kIdle);
  Append(path, "2\n2,3\n");
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"1,2", "2,3"}));
}

TEST(MonitorFileSource, RestartsWhenTheFileIsTruncated) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  Append(path, "time,x\n0,1\n1,2\n2,3\n");
  auto source = OpenFileSource(path, /*follow=*/true);
  EXPECT_EQ(Lines(*source, 4).size(), 4u);
  std::ofstream(path, std::ios::trunc | std::ios::binary) << "time,x\n";
  std::string line;
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  EXPECT_NE(source->TakeNotice().find("truncated"), std::string::npos);
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"time,x"}));
}

TEST(MonitorFileSource, RestartsOnTheNewFileAfterARotation) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  Append(path, "time,x\n0,1\n");
  auto source = OpenFileSource(path, /*follow=*/true);
  EXPECT_EQ(Lines(*source, 2).size(), 2u);
  // Rows written to the old file before the rename are still read.
  Append(path, "1,2\n");
  std::filesystem::rename(path, dir.File("log.csv.1"));
  Append(path, "time,x\n100,5\n");
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"1,2"}));
  std::string line;
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  EXPECT_NE(source->TakeNotice().find("rotation"), std::string::npos);
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"time,x", "100,5"}));
}

TEST(MonitorFileSource, AMissingFileIsAnInputError) {
  try {
    (void)OpenFileSource("/nonexistent/log.csv", true);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "/nonexistent/log.csv: cannot open the file to monitor: No such file or directory");
  }
}

TEST(MonitorDescriptorSource, ReadsAPipeUntilItCloses) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  auto source = OpenDescriptorSource(fds[0]);
  std::string line;
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kIdle);
  const std::string text = "time,x\n0,1\n1,";
  ASSERT_EQ(::write(fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"time,x", "0,1"}));
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kIdle);
  ASSERT_EQ(::write(fds[1], "2", 1), 1);
  ::close(fds[1]);
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"1,2"}));
  EXPECT_EQ(NextEvent(*source, &line), Event::kEnd);
  ::close(fds[0]);
}

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void Send(int fd, const std::string& text) {
  ASSERT_EQ(::send(fd, text.data(), text.size(), MSG_NOSIGNAL), static_cast<ssize_t>(text.size()));
}

TEST(MonitorTcpSource, EachConnectionIsANewStreamAndClientsMayComeAndGo) {
  int port = 0;
  auto source = OpenTcpSource("127.0.0.1:0", &port);
  ASSERT_GT(port, 0);
  std::string line;
  EXPECT_EQ(source->Next(&line, kWaitMs), Event::kIdle);

  const int first = Connect(port);
  ASSERT_GE(first, 0);
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  Send(first, "time,x\n0,1\n");
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"time,x", "0,1"}));
  Send(first, "1,2,3\n3.00,0,0.");  // the disconnect cuts the second row: not data
  ::close(first);
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"1,2,3"}));
  std::string notice;
  for (int i = 0; i < kMaxTries && notice.empty(); ++i) {
    EXPECT_NE(source->Next(&line, kWaitMs), Event::kLine) << line;
    notice = source->TakeNotice();
  }
  EXPECT_NE(notice.find("disconnected in the middle of a row (9 bytes, dropped)"),
            std::string::npos)
      << notice;

  const int second = Connect(port);
  ASSERT_GE(second, 0);
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  Send(second, "time,x\n5,6\n");
  EXPECT_EQ(Lines(*source, 2), (std::vector<std::string>{"time,x", "5,6"}));

  // A third client replaces the second one.
  const int third = Connect(port);
  ASSERT_GE(third, 0);
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  EXPECT_NE(source->TakeNotice().find("previous one is closed"), std::string::npos);
  Send(third, "time,x\n");
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"time,x"}));
  ::close(second);
  ::close(third);
}

// A client that sends bytes without a newline: the source hands control
// back after every chunk (a stop request is seen), keeps at most one line of
// kMaxLineBytes, drops the overlong line up to its newline and says so.
TEST(MonitorTcpSource, AnEndlessLineIsDroppedAndNeverHoldsTheReader) {
  int port = 0;
  auto source = OpenTcpSource("127.0.0.1:0", &port);
  const int client = Connect(port);
  ASSERT_GE(client, 0);
  std::string line;
  ASSERT_EQ(NextEvent(*source, &line), Event::kRestart);
  Send(client, "time,x\n");
  EXPECT_EQ(Lines(*source, 1), (std::vector<std::string>{"time,x"}));
  const std::string block(1 << 16, '7');
  std::thread flood([&] {
    for (int i = 0; i < 48; ++i) Send(client, block);  // 3 MiB, no newline
    Send(client, "\n1,2\n");
  });
  std::vector<std::string> got;
  int calls = 0;
  for (; calls < 20 * kMaxTries && got.empty(); ++calls) {
    if (source->Next(&line, kWaitMs) == Event::kLine) got.push_back(line);
  }
  flood.join();
  EXPECT_EQ(got, (std::vector<std::string>{"1,2"}));
  EXPECT_GT(calls, 16) << "the flood was read in fewer calls than chunks: no chance to stop";
  EXPECT_NE(source->TakeNotice().find("skipped a line longer than 1 MiB (1 so far)"),
            std::string::npos);
  ::close(client);
}

TEST(MonitorTcpSource, BadAddressesNameTheOption) {
  const auto message = [](const std::string& address) {
    try {
      int port = 0;
      (void)OpenTcpSource(address, &port);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("127.0.0.1:http"),
            "column 'listen': '127.0.0.1:http' is not HOST:PORT with a port in 0..65535");
  EXPECT_EQ(message("127.0.0.1:70000"),
            "column 'listen': '127.0.0.1:70000' is not HOST:PORT with a port in 0..65535");
  EXPECT_EQ(message("example.org:5000"),
            "column 'listen': 'example.org:5000' is not an IPv4 address and port");
}

TEST(MonitorAddress, APortAloneMeansLoopback) {
  std::string host;
  int port = 0;
  ParseAddress("8080", "--serve", &host, &port);
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  ParseAddress("localhost:0", "--serve", &host, &port);
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 0);
  ParseAddress("0.0.0.0:9000", "--serve", &host, &port);
  EXPECT_EQ(host, "0.0.0.0");
}

TEST(MonitorAlertRunner, RunsTheCommandWithTheEvaluationInItsEnvironment) {
  TempDir dir;
  const std::string out = dir.File("alert.txt");
  AlertRunner runner("printf '%s %s' \"$LYAPCERT_STATUS\" \"$LYAPCERT_T\" > '" + out +
                     "'; echo to-stdout; exit 3");
  ASSERT_TRUE(runner.enabled());
  ASSERT_EQ(runner.Run({{"LYAPCERT_STATUS", "not_certified"}, {"LYAPCERT_T", "132"}}), "");
  std::vector<std::string> notes;
  for (int i = 0; i < kMaxTries && runner.running() > 0; ++i) {
    const auto more = runner.Reap();
    notes.insert(notes.end(), more.begin(), more.end());
    ::usleep(kWaitMs * 1000);
  }
  ASSERT_EQ(runner.running(), 0u);
  EXPECT_EQ(notes, std::vector<std::string>{"on_alert command exited with status 3"});
  std::ifstream in(out);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "not_certified 132");
}

}  // namespace
}  // namespace lyapcert::monitor
