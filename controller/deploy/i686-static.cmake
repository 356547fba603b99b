# CMake toolchain file: fully static 32-bit x86 Linux executables for the DARwIn-OP's own PC (Intel
# Atom Z530, i686 only, an old Ubuntu), built on Debian 12 with g++-multilib (g++ -m32) and the i386
# multiarch libraries (libyaml-cpp-dev:i386 ships libyaml-cpp.a). Installed by ./install-deps.
#   cmake -S controller/deploy -B build/i686 -DCMAKE_TOOLCHAIN_FILE=controller/deploy/i686-static.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(CMAKE_LIBRARY_ARCHITECTURE i386-linux-gnu)   # find_library / find_package look in /usr/lib/i386-linux-gnu

# The compiler is Debian's own gcc/g++ (multilib). DARWIN_I686_CXX / _CC (environment) name another.
if(NOT CMAKE_C_COMPILER)
  set(CMAKE_C_COMPILER "$ENV{DARWIN_I686_CC}")
  if(NOT CMAKE_C_COMPILER)
    set(CMAKE_C_COMPILER gcc)
  endif()
endif()
if(NOT CMAKE_CXX_COMPILER)
  set(CMAKE_CXX_COMPILER "$ENV{DARWIN_I686_CXX}")
  if(NOT CMAKE_CXX_COMPILER)
    set(CMAKE_CXX_COMPILER g++)
  endif()
endif()

# -march=i686: runs on any 32-bit x86 PC from the Pentium Pro on, the Atom Z530 included (x87 floating
# point). An Atom-only build could use "-march=bonnell -mfpmath=sse" (SSE2/SSE3/SSSE3).
set(DARWIN_I686_ARCH_FLAGS "-march=i686" CACHE STRING "target CPU flags of the static i686 build")
# Not position independent: a static executable, and on i386 PIC costs a register.
set(CMAKE_C_FLAGS_INIT "-m32 ${DARWIN_I686_ARCH_FLAGS} -fno-pie")
set(CMAKE_CXX_FLAGS_INIT "-m32 ${DARWIN_I686_ARCH_FLAGS} -fno-pie")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-m32 -static -no-pie")

# Programs (the build tools) are the host's; libraries and headers come from the i386 multiarch paths
# and the architecture-independent /usr/include.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
