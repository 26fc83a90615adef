// The one error of vergence::record: a file that cannot be opened, written or read, with the
// file's name, the byte offset where it applies and what was wrong in the message.
#pragma once

#include <stdexcept>

namespace vergence::record {

class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vergence::record
