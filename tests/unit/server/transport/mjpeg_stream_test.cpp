// What an MJPEG stream writes: each frame once as a part, the last part again when the view is
// still, nothing before the first frame, and its end when the session closes it.
#include "server/transport/mjpeg_stream.h"

#include <gtest/gtest.h>

#include <thread>

namespace de {
namespace {

using std::chrono::milliseconds;

SessionFrame frame_of(std::uint64_t seq, std::size_t jpeg_bytes) {
  SessionFrame f;
  f.header.seq = seq;
  f.jpeg = std::make_shared<const std::vector<unsigned char>>(jpeg_bytes, static_cast<unsigned char>(seq));
  return f;
}

struct Written {
  std::vector<std::string> parts;
  bool fail = false;
  MjpegWriter::Write write() {
    return [this](const char* data, std::size_t size) {
      parts.emplace_back(data, size);
      return !fail;
    };
  }
};

TEST(MjpegWriter, WritesEachFrameOnceAndTellsTheSession) {
  auto sink = std::make_shared<MjpegSink>();
  MjpegWriter writer(sink, milliseconds(1), milliseconds(60000));
  Written out;
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::going_on);
  EXPECT_TRUE(out.parts.empty()) << "nothing before the first frame";
  int done = 0;
  sink->send_frame(frame_of(7, 100), [&] { ++done; });
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::going_on);
  ASSERT_EQ(out.parts.size(), 1u);
  EXPECT_EQ(out.parts[0], mjpeg_part(frame_of(7, 100)));
  EXPECT_EQ(done, 1);
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::going_on);
  EXPECT_EQ(out.parts.size(), 1u) << "a still view within the resend interval sends nothing";
}

TEST(MjpegWriter, AStillViewSendsItsLastFrameAgain) {
  auto sink = std::make_shared<MjpegSink>();
  MjpegWriter writer(sink, milliseconds(1), milliseconds(20));
  Written out;
  sink->send_frame(frame_of(3, 10), [] {});
  writer.next(out.write());
  std::this_thread::sleep_for(milliseconds(30));
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::going_on);
  ASSERT_EQ(out.parts.size(), 2u);
  EXPECT_EQ(out.parts[1], out.parts[0]);
}

TEST(MjpegWriter, AFailedWriteEndsTheStreamAndStillFreesTheSession) {
  auto sink = std::make_shared<MjpegSink>();
  MjpegWriter writer(sink, milliseconds(1), milliseconds(20));
  Written out;
  out.fail = true;
  int done = 0;
  sink->send_frame(frame_of(1, 10), [&] { ++done; });
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::failed);
  EXPECT_EQ(done, 1) << "the session would wait for ever for a frame nobody writes";
}

TEST(MjpegWriter, ASessionThatClosesEndsTheStream) {
  auto sink = std::make_shared<MjpegSink>();
  MjpegWriter writer(sink, milliseconds(1), milliseconds(20));
  Written out;
  sink->send_frame(frame_of(1, 10), [] {});
  writer.next(out.write());
  sink->close("closed by DELETE");
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::ended);
  int dropped = 0;
  sink->send_frame(frame_of(2, 10), [&] { ++dropped; });
  EXPECT_EQ(dropped, 1) << "a frame sent to a closed stream is let go at once";
  EXPECT_EQ(writer.next(out.write()), MjpegWriter::Step::ended);
  EXPECT_EQ(out.parts.size(), 1u);
}

TEST(MjpegPart, FramesTheJpegWithItsLengthAndHeader) {
  const std::string part = mjpeg_part(frame_of(5, 4));
  EXPECT_EQ(part.rfind(std::string("--") + kMjpegBoundary + "\r\nContent-Type: image/jpeg\r\nContent-Length: 4\r\nX-Frame: {", 0),
            0u)
      << part;
  EXPECT_EQ(part.substr(part.size() - 8), std::string("\r\n\5\5\5\5\r\n"));
}

}  // namespace
}  // namespace de
