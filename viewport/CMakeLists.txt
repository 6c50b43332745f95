# the OpenGL viewport (issue 9)
