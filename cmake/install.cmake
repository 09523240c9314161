# What `cmake --install BUILD --prefix DIR` puts under DIR (also the contents of the Debian
# package, cmake/package.cmake): bin/spinshear (apps/CMakeLists.txt), its man pages
# (share/man/man1, apps/CMakeLists.txt), the ready campaign files and the docs. The executable
# links the project's libraries statically and reads nothing from the source tree at run time.

install(DIRECTORY ${PROJECT_SOURCE_DIR}/campaigns/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/spinshear/campaigns
        FILES_MATCHING PATTERN "*.toml")
# README.md links docs/*.md relatively; the same layout keeps the links working.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
