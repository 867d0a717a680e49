// One error type for everything the user can get wrong: it carries where (file, line, key) and what.
#pragma once
#include <stdexcept>
#include <string>

namespace creepdem {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace creepdem
