# The VTK filter from VTK's Python, the ParaView plugin from pvpython, the
# same under MPI with pvbatch (2 and 3 ranks against a serial run), and a
# render to PNG under xvfb-run.
find_program(SHREC_PVPYTHON pvpython REQUIRED)
find_program(SHREC_PVBATCH pvbatch REQUIRED)
find_program(SHREC_MPIEXEC mpiexec REQUIRED)
find_program(SHREC_XVFB_RUN xvfb-run)

set(data "${CMAKE_BINARY_DIR}/tests/ffi/data")
set(plugin "${SHREC_PARAVIEW_PLUGIN_DIR}/SharpIsosurface.so")
set(out "${CMAKE_CURRENT_BINARY_DIR}")

add_test(NAME vtk_python
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SHREC_VTK_PYTHONPATH} SHREC_FFI_DATA=${data}
          PYTHONDONTWRITEBYTECODE=1
          ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_vtk_filter.py")
add_test(NAME paraview_plugin
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SHREC_VTK_PYTHONPATH} ${SHREC_PVPYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/pv_plugin.py" "${plugin}" "${data}")

# pvbatch: the 200^3 CT Flange of the FFI data, serial first.
set(mpi ${SHREC_MPIEXEC} --allow-run-as-root --oversubscribe)
add_test(NAME paraview_pvbatch_serial
  COMMAND ${SHREC_PVBATCH} "${CMAKE_CURRENT_SOURCE_DIR}/pv_parallel.py" "${plugin}"
          "${data}/flange-ct.nrrd" "${out}/serial.json" --contour)
set_tests_properties(paraview_pvbatch_serial PROPERTIES FIXTURES_SETUP pv_serial)
foreach (ranks 2 3)
  add_test(NAME paraview_pvbatch_mpi${ranks}
    COMMAND ${mpi} -n ${ranks} ${SHREC_PVBATCH} "${CMAKE_CURRENT_SOURCE_DIR}/pv_parallel.py"
            "${plugin}" "${data}/flange-ct.nrrd" "${out}/mpi${ranks}.json" "${out}/serial.json"
            --contour)
  set_tests_properties(paraview_pvbatch_mpi${ranks} PROPERTIES FIXTURES_REQUIRED pv_serial)
endforeach ()

if (SHREC_XVFB_RUN)
  add_test(NAME paraview_render_png
    COMMAND ${SHREC_XVFB_RUN} -a ${SHREC_PVPYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/pv_render.py"
            "${plugin}" "${data}/flange-ct.nrrd" "${out}/render.png")
else ()
  message(WARNING "xvfb-run not found: the ParaView render test is not run")
endif ()

set_tests_properties(vtk_python paraview_plugin paraview_pvbatch_serial
  PROPERTIES FIXTURES_REQUIRED ffi_data)
foreach (t paraview_pvbatch_mpi2 paraview_pvbatch_mpi3)
  set_tests_properties(${t} PROPERTIES FIXTURES_REQUIRED "ffi_data;pv_serial")
endforeach ()
if (SHREC_XVFB_RUN)
  set_tests_properties(paraview_render_png PROPERTIES FIXTURES_REQUIRED ffi_data)
endif ()
