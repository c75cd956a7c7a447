// The one Catch2 main of ftimu_tests; every other tests/*.cpp holds test cases.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
