# The Debian package: `cpack --config BUILD/CPackConfig.cmake` (or `cmake --build BUILD
# --target package`) writes spinshear_<project version>_amd64.deb with the install of
# cmake/install.cmake under /usr. Its Depends are computed by dpkg-shlibdeps from the libraries
# the stripped executable links (all of them Debian's); gnuplot draws --plot, sqlite3 and Slurm
# are for users of the stores and the cluster backend.
set(SPINSHEAR_PACKAGE_MAINTAINER "spinshear maintainers <maintainers@spinshear.invalid>"
    CACHE STRING "Maintainer field of the Debian package")

# cpack (and the install target) package what is built and never start a build themselves:
# the package test runs cpack inside ctest, where a rebuild would relink binaries that other
# tests are running. Build first (scripts/build.sh), then cpack.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME spinshear)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "sheared, torqued 2D frictional disks and their micropolar constitutive laws")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
    "A lean 2D DEM engine shears frictional disks between Lees-Edwards boundaries with an\n"
    "external torque and writes every collision into SQLite stores; a campaign runner sweeps\n"
    "parameter grids on one machine or a Slurm cluster, and an analysis library turns the\n"
    "stores into figure tables. Ready campaigns: /usr/share/spinshear/campaigns.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${SPINSHEAR_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The Python module (/usr/lib/python3/dist-packages/spinshear) is built for Debian's python3 and
# reads stores into pandas DataFrames.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "gnuplot-nox | gnuplot, python3 (>= 3.11), python3 (<< 3.12), python3-numpy, python3-pandas")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "sqlite3, slurm-client")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
