# cmake -DNM=<nm> -DBINARY=<longmapd> -P no_synthetic_symbols.cmake
#
# Fails when the binary holds a symbol of the synthetic-data code (DESIGN.md: the daemon links no
# generator): shared/sim's paper-scale localization maps, descriptors and benchmark
# (longmap_sim_loc) and mapper/synthetic's pose graphs, VI maps and sessions
# (longmap_mapper_synthetic). The rendered world of longmap_sim is allowed: drivers/sim makes a
# live source of it. Static libraries only bring the objects something uses, so what counts is
# the linked binary, not its link line.
if(NOT NM OR NOT BINARY)
  message(FATAL_ERROR "usage: cmake -DNM=<nm> -DBINARY=<binary> -P no_synthetic_symbols.cmake")
endif()
execute_process(COMMAND ${NM} -C ${BINARY} RESULT_VARIABLE result OUTPUT_VARIABLE symbols
                ERROR_VARIABLE errors)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${NM} -C ${BINARY} failed (${result}): ${errors}")
endif()
# A stripped or empty binary would pass any search: it must at least show the daemon's own code.
if(NOT symbols MATCHES "longmap::daemon::")
  message(FATAL_ERROR "${BINARY}: no longmap::daemon:: symbol, so nothing can be checked")
endif()
set(forbidden "longmap::synthetic::|longmap::sim::(SyntheticMap|SyntheticQuery|GenerateSynthetic|AppearanceModel|FastNormalSampler|LocalizationBenchmark|RunLocalizationBenchmark)")
string(REGEX MATCH "${forbidden}" any "${symbols}")
if(any)
  string(REPLACE ";" "," symbols "${symbols}")
  string(REPLACE "\n" ";" symbols "${symbols}")
  list(FILTER symbols INCLUDE REGEX "${forbidden}")
  set(found ${symbols})
  list(LENGTH found count)
  list(SUBLIST found 0 10 shown)
  list(JOIN shown "\n  " shown)
  message(FATAL_ERROR "${BINARY} links synthetic-data code (${count} symbols), e.g.\n  ${shown}")
endif()
message(STATUS "${BINARY}: no synthetic-data symbol")
