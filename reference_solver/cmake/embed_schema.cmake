# Writes scenes/schema.toml into a C++ source as a raw string (cmake -DIN= -DOUT= -P).
file(READ ${IN} CONTENT)
string(FIND "${CONTENT}" ")SCHEMA\"" BAD)
if(NOT BAD EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter")
endif()
file(WRITE ${OUT}.tmp "// Generated from scenes/schema.toml; do not edit.\n#include \"schema.hpp\"\nnamespace dem2d {\nconst char* const kSchemaText = R\"SCHEMA(${CONTENT})SCHEMA\";\n}\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
