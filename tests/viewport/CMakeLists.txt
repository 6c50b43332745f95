# viewport tests: meshes and OCIO need no GL; the renderer suites are GUI tests (xvfb-run).
mg_add_test(test_viewport_mesh SOURCES test_viewport_mesh.cpp LIBS mesograph_viewport)
mg_add_test(test_viewport_ocio SOURCES test_viewport_ocio.cpp LIBS mesograph_viewport)
mg_add_test(test_viewport_render SOURCES test_viewport_render.cpp LIBS mesograph_viewport
            mesograph_nodes GUI)
# BTF shading: the GL-free models and CPU renderer; the GPU material against them (xvfb-run).
mg_add_test(test_viewport_btf SOURCES test_viewport_btf.cpp LIBS mesograph_viewport_core)
mg_add_test(test_viewport_btf_render SOURCES test_viewport_btf_render.cpp LIBS mesograph_viewport
            GUI)
