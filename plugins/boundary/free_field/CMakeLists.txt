# 2D only (plane-strain columns beside the soil): a 3D case asking for it is told by the loader
# that free_field offers only 2D. Its 3D form (columns on four sides) is issue 16 section 2.
seisph_add_plugin(free_field SOURCES free_field.cpp DIMENSIONS 2)
