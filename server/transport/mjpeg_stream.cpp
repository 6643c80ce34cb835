#include "server/transport/mjpeg_stream.h"

namespace de {

void MjpegSink::send_frame(const SessionFrame& frame, std::function<void()> done) {
  std::function<void()> dropped;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (closed_) {
      dropped = std::move(done);
    } else {
      frame_ = frame;
      done_ = std::move(done);
    }
  }
  if (dropped) dropped();
  ready_.notify_all();
}

void MjpegSink::close(const std::string&) {
  std::function<void()> done;
  {
    std::lock_guard<std::mutex> g(lock_);
    closed_ = true;
    frame_.reset();
    done = std::move(done_);
  }
  if (done) done();
  ready_.notify_all();
}

bool MjpegSink::closed() const {
  std::lock_guard<std::mutex> g(lock_);
  return closed_;
}

std::optional<SessionFrame> MjpegSink::next(std::chrono::milliseconds timeout, std::function<void()>& done) {
  std::unique_lock<std::mutex> g(lock_);
  ready_.wait_for(g, timeout, [&] { return closed_ || frame_.has_value(); });
  if (closed_ || !frame_) return std::nullopt;
  done = std::move(done_);
  return std::exchange(frame_, std::nullopt);
}

std::string mjpeg_part(const SessionFrame& frame) {
  std::string part = std::string("--") + kMjpegBoundary +
                     "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(frame.jpeg->size()) +
                     "\r\nX-Frame: " + json_text(header_json(frame.header)) + "\r\n\r\n";
  part.append(reinterpret_cast<const char*>(frame.jpeg->data()), frame.jpeg->size());
  part += "\r\n";
  return part;
}

MjpegWriter::Step MjpegWriter::next(const Write& write) {
  std::function<void()> done;
  const auto frame = sink_->next(wait_, done);
  if (!frame) {
    if (sink_->closed()) return Step::ended;
    if (last_part_.empty() || std::chrono::steady_clock::now() - last_at_ < resend_) return Step::going_on;
    last_at_ = std::chrono::steady_clock::now();
    return write(last_part_.data(), last_part_.size()) ? Step::going_on : Step::failed;
  }
  last_part_ = mjpeg_part(*frame);
  last_at_ = std::chrono::steady_clock::now();
  const bool ok = write(last_part_.data(), last_part_.size());
  if (done) done();  // written or not, the session may render again
  return ok ? Step::going_on : Step::failed;
}

}  // namespace de
