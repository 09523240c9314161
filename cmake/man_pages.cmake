# Script mode: the man pages of BINARY, made by help2man from the very --help texts the program
# prints: spinshear(1) and one page per command and nested command, spinshear-simulate(1),
# spinshear-report-cost(1), ..., found in the "Subcommands:" lists of the --help texts (so a
# new command gets its page without a list to keep). Writes OUTPUT_DIR/*.1.gz afresh.
#   cmake -DBINARY=... -DHELP2MAN=... -DOUTPUT_DIR=... -P man_pages.cmake
execute_process(COMMAND ${BINARY} --version OUTPUT_VARIABLE version_line
                OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
string(REGEX REPLACE "^spinshear " "" version "${version_line}")

# The commands below WORDS (a space-separated command path, "" for the program itself).
function(subcommands_of words out)
  separate_arguments(args UNIX_COMMAND "${words} --help")
  execute_process(COMMAND ${BINARY} ${args} OUTPUT_VARIABLE help COMMAND_ERROR_IS_FATAL ANY)
  set(found "")
  set(in_list FALSE)
  string(REPLACE "\n" ";" lines "${help}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^Subcommands:")
      set(in_list TRUE)
    elseif(in_list AND line MATCHES "^  ([a-z][a-z0-9-]*)( |$)")
      list(APPEND found "${CMAKE_MATCH_1}")
    elseif(in_list AND NOT line MATCHES "^ ")
      set(in_list FALSE)
    endif()
  endforeach()
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

set(pages "")        # page names, e.g. spinshear-report-cost
set(page_words "")   # their command paths joined by '+', e.g. report+cost ('.': the program)
set(queue "")
subcommands_of("" top)
foreach(c IN LISTS top)
  list(APPEND queue "${c}")
endforeach()
list(APPEND pages spinshear)
list(APPEND page_words ".")
while(queue)
  list(POP_FRONT queue path)
  string(REPLACE "+" " " words "${path}")
  string(REPLACE "+" "-" name "${path}")
  list(APPEND pages "spinshear-${name}")
  list(APPEND page_words "${path}")
  subcommands_of("${words}" nested)
  foreach(n IN LISTS nested)
    list(APPEND queue "${path}+${n}")
  endforeach()
endwhile()

set(see_also "")
foreach(page IN LISTS pages)
  list(APPEND see_also "\\fB${page}\\fR(1)")
endforeach()
string(REPLACE ";" ",\n" see_also "${see_also}")

file(REMOVE_RECURSE ${OUTPUT_DIR})
file(MAKE_DIRECTORY ${OUTPUT_DIR})
set(include_file ${OUTPUT_DIR}/see_also.h2m)
file(WRITE ${include_file} "[SEE ALSO]\n${see_also}\n.PP\n`spinshear help TOPIC` for the campaign keys and the units; the docs in /usr/share/doc/spinshear (or PREFIX/share/doc/spinshear) and the campaign files in PREFIX/share/spinshear/campaigns.\n")

list(LENGTH pages count)
math(EXPR last "${count} - 1")
foreach(i RANGE ${last})
  list(GET pages ${i} page)
  list(GET page_words ${i} path)
  string(REPLACE "+" " " words "${path}")
  if(path STREQUAL ".")
    set(words "")
  endif()
  # The NAME line is the first line of the command's --help: its description.
  separate_arguments(args UNIX_COMMAND "${words} --help")
  execute_process(COMMAND ${BINARY} ${args} OUTPUT_VARIABLE help COMMAND_ERROR_IS_FATAL ANY)
  string(REGEX MATCH "^[^\n]*" summary "${help}")
  string(REGEX REPLACE "^spinshear: " "" summary "${summary}")
  if(page STREQUAL "spinshear")
    set(version_string "spinshear ${version}")
  else()
    set(version_string "${page} (spinshear) ${version}")
  endif()
  # --locale=C.UTF-8: help2man's default locale, C, turns every non-ASCII character of the help
  # texts (ν, τ̃, §) into "??".
  execute_process(
    COMMAND ${HELP2MAN} --locale=C.UTF-8 --no-info --section=1 --manual=spinshear "--name=${summary}"
            "--help-option=${words} --help" "--version-string=${version_string}"
            --include=${include_file} --output=${OUTPUT_DIR}/${page}.1 ${BINARY}
    RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "help2man failed for ${page}: ${errors}")
  endif()
  # Debian's man pages are gzip-compressed; -n keeps the archive free of a time stamp.
  execute_process(COMMAND gzip -9nf ${OUTPUT_DIR}/${page}.1 COMMAND_ERROR_IS_FATAL ANY)
endforeach()
file(REMOVE ${include_file})
