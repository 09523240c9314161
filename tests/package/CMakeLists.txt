# What a user gets: the code version a result cites, the installed tree, the Debian package and
# the setup script without root. Shell tests of the built binary and of the install rules; the
# prefix lets `ctest -R package` select them.
add_test(NAME package.VersionNamesTheCommitInStoresAndCsv
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/version_test.sh $<TARGET_FILE:spinshear>
          ${PROJECT_VERSION} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.VersionNamesTheCommitInStoresAndCsv PROPERTIES TIMEOUT 120)

add_test(NAME package.IdentityCheckTellsOneAlteredValueFromTheSameBuild
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/identity_check_test.sh $<TARGET_FILE:spinshear>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(package.IdentityCheckTellsOneAlteredValueFromTheSameBuild
  PROPERTIES TIMEOUT 300)

add_test(NAME package.InstalledCopyRunsACampaignOutsideTheClone
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.InstalledCopyRunsACampaignOutsideTheClone PROPERTIES TIMEOUT 180)

add_test(NAME package.HelpTopicsAndManPagesShowTheDocsAndTheHelp
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/help_test.sh $<TARGET_FILE:spinshear>
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/apps/man)
set_tests_properties(package.HelpTopicsAndManPagesShowTheDocsAndTheHelp PROPERTIES TIMEOUT 120)

# The Debian package needs dpkg-deb and dpkg-shlibdeps (Debian's dpkg-dev, in build-essential).
find_program(DPKG_SHLIBDEPS dpkg-shlibdeps)
find_program(DPKG_DEB dpkg-deb)
if(DPKG_SHLIBDEPS AND DPKG_DEB)
  add_test(NAME package.DebianPackageDeclaresItsLibrariesAndRuns
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
  set_tests_properties(package.DebianPackageDeclaresItsLibrariesAndRuns PROPERTIES TIMEOUT 300)
else()
  message(WARNING "dpkg-deb or dpkg-shlibdeps not found: the Debian package test is not part "
                  "of this build's suite (not a Debian system?)")
endif()

add_test(NAME package.SetupWithoutRootChecksOrAdvises
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(package.SetupWithoutRootChecksOrAdvises PROPERTIES TIMEOUT 60)

add_test(NAME package.DemoBuildsTheExecutableAlone
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(package.DemoBuildsTheExecutableAlone PROPERTIES TIMEOUT 60)
