#include "vergence/boot/server.hpp"

namespace vergence::boot {

namespace {

using headlink::MessageId;

}  // namespace

void Server::begin(std::uint64_t now_us) {
  slot_valid_ = updater_.check_slot().valid();
  next_status_us_ = now_us;
  sink_.send(hello_);
}

void Server::handle(std::uint8_t message_id, std::span<const std::uint8_t> payload,
                    std::uint64_t now_us) {
  headlink::Error err = headlink::Error::ok;
  // Only the messages the bootloader serves are decoded (a generic dispatch would link a
  // decoder for every message of the catalogue); others are ignored.
  switch (static_cast<MessageId>(message_id)) {
    case MessageId::hello:
      sink_.send(hello_);
      return;
    case MessageId::boot_enter: {
      headlink::BootEnter m;
      err = headlink::decode(payload, m);
      if (err != headlink::Error::ok) break;
      headlink::BootAck reply;
      reply.tag = m.tag;
      reply.request = MessageId::boot_enter;
      reply.error = m.magic == headlink::kBootEnterMagic ? headlink::BootError::ok
                                                         : headlink::BootError::bad_magic;
      sink_.send(reply);
      return;
    }
    case MessageId::boot_erase: {
      headlink::BootErase m;
      err = headlink::decode(payload, m);
      if (err != headlink::Error::ok) break;
      const headlink::BootAck reply = updater_.erase(m);
      slot_valid_ = false;  // the header's sector is erased first
      sink_.send(reply);
      return;
    }
    case MessageId::boot_write: {
      headlink::BootWrite m;
      err = headlink::decode(payload, m);
      if (err != headlink::Error::ok) break;
      sink_.send(updater_.write(m));
      return;
    }
    case MessageId::boot_verify: {
      headlink::BootVerify m;
      err = headlink::decode(payload, m);
      if (err != headlink::Error::ok) break;
      const headlink::BootAck reply = updater_.verify(m);
      if (reply.error == headlink::BootError::ok) slot_valid_ = true;
      sink_.send(reply);
      return;
    }
    case MessageId::boot_jump: {
      headlink::BootJump m;
      err = headlink::decode(payload, m);
      if (err != headlink::Error::ok) break;
      const headlink::BootAck reply = updater_.jump(m);
      if (reply.error == headlink::BootError::ok) reset_at_us_ = now_us + kJumpDelayUs;
      sink_.send(reply);
      return;
    }
    default:
      return;
  }
  headlink::Ack nack;
  nack.request = static_cast<MessageId>(message_id);
  nack.code = headlink::AckCode::decode_error;
  nack.detail = static_cast<std::uint8_t>(err);
  sink_.send(nack);
}

void Server::poll(std::uint64_t now_us) {
  if (now_us < next_status_us_) return;
  next_status_us_ = now_us + headlink::kNodeStatusPeriodUs;
  headlink::NodeStatus st;
  st.timestamp_us = static_cast<std::uint32_t>(now_us);
  st.seq = status_seq_++;
  st.mode = headlink::NodeMode::bootloader;
  st.health = slot_valid_ ? headlink::Health::nominal : headlink::Health::caution;
  sink_.send(st);
}

}  // namespace vergence::boot
