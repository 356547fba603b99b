#pragma once
// Internal: termios2 / BOTHER access. Lives in its own translation unit because <asm/termbits.h> and
// <termios.h> cannot be included together.
#include <cstdint>

namespace darwin::hil::detail {

// Sets input and output rate to `baud` with BOTHER (TCSETS2), keeping the other termios2 fields.
// Returns 0 or an errno value.
int set_baud_bother(int fd, std::uint32_t baud);
// Reads back the output rate (TCGETS2). Returns 0 or an errno value.
int get_baud_termios2(int fd, std::uint32_t& baud);

}  // namespace darwin::hil::detail
