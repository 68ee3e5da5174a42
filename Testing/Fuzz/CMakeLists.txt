# libFuzzer targets for every parser of outside input that is ours (issue #9). A project of
# its own, built with Debian's clang (scripts: Testing/Fuzz/fuzz.sh): the Logic libraries
# that read outside input (Core, Intake) are compiled here with coverage instrumentation and
# AddressSanitizer + UndefinedBehaviorSanitizer; each target feeds its input to the real
# parser. A target's contract is the product's: bad input ends in InputError (one line),
# anything else (a crash, a sanitizer report, another exception, a hang, runaway memory)
# is a finding.
cmake_minimum_required(VERSION 3.16)
project(NeuroGlowFuzz LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "The fuzz targets need clang (libFuzzer): configure with CXX=clang++ CC=clang")
endif()

get_filename_component(root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
find_package(ParaView 5.11 REQUIRED) # its bundled VTK, as the product builds against
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)

set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
add_compile_options(${sanitize} -fsanitize=fuzzer-no-link)
add_link_options(-fsanitize=address,undefined)

# The product's own libraries, unchanged: the targets fuzz what ships. The one file that
# includes ITK's headers is compiled with g++ (Debian's ITK headers refuse clang); like ITK
# itself it is not instrumented. Same libstdc++, so the ABI is the same.
cmake_policy(SET CMP0118 NEW) # the generated object is seen from Core's directory
set(NEUROGLOW_ITK_NIFTI_OBJECT ${CMAKE_CURRENT_BINARY_DIR}/ItkNifti.o)
set(itk_includes)
foreach(dir ${ITK_INCLUDE_DIRS})
  if(NOT dir STREQUAL "/usr/include") # already g++'s own; -isystem on it breaks <cstdlib>
    list(APPEND itk_includes -isystem ${dir})
  endif()
endforeach()
add_custom_command(OUTPUT ${NEUROGLOW_ITK_NIFTI_OBJECT}
  COMMAND g++ -std=c++17 -O2 -g -fPIC ${itk_includes} -I${root}/Logic/Core
    -c ${root}/Logic/Core/ItkNifti.cxx -o ${NEUROGLOW_ITK_NIFTI_OBJECT}
  DEPENDS ${root}/Logic/Core/ItkNifti.cxx ${root}/Logic/Core/ItkNifti.h
  COMMENT "ItkNifti.cxx with g++ (ITK's headers)" VERBATIM)
set(NEUROGLOW_WARNINGS -Wall -Wextra)
set(NEUROGLOW_BUILD_TESTING OFF)
add_subdirectory(${root}/Logic/Core Core)
add_subdirectory(${root}/Logic/Intake Intake)
add_custom_target(NeuroGlowItkNiftiGxx DEPENDS ${NEUROGLOW_ITK_NIFTI_OBJECT})
add_dependencies(NeuroGlowCore NeuroGlowItkNiftiGxx)

# neuroglow_add_fuzzer(NAME SOURCE LIBS...)
function(neuroglow_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

neuroglow_add_fuzzer(FuzzNifti NiftiFuzzer.cxx NeuroGlowCore)
neuroglow_add_fuzzer(FuzzDicom DicomFuzzer.cxx NeuroGlowIntake)
neuroglow_add_fuzzer(FuzzIgtlMessage IgtlMessageFuzzer.cxx NeuroGlowIntake)
neuroglow_add_fuzzer(FuzzTransferFunction TransferFunctionFuzzer.cxx NeuroGlowCore)
neuroglow_add_fuzzer(FuzzSessionLog SessionLogFuzzer.cxx NeuroGlowIntake)

# Seeds that are not files of their own in the real data: IGTL messages and a session log,
# made by the product's encoder and recorder from the real NIfTI runs.
add_executable(MakeFuzzSeeds MakeFuzzSeeds.cxx)
target_link_libraries(MakeFuzzSeeds PRIVATE NeuroGlowIntake)
