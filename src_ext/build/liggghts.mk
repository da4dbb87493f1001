# Compile build/src into the MPI executable build/bin/liggghts (called by the top Makefile).
# Objects live in build/obj with gcc dependency files (-MMD -MP): editing one src_ext file
# recompiles only the objects that include it. ccache is used when it is installed.
BUILD   ?= build
SRC     := $(BUILD)/src
OBJDIR  := $(BUILD)/obj
EXE     := $(BUILD)/bin/liggghts
CCACHE  := $(shell command -v ccache 2>/dev/null)
CXX     := $(CCACHE) mpicxx
OPT     ?= -O2 -funroll-loops -fstrict-aliasing
# VTK (Debian's libvtk9-dev) enables dump custom/vtk, dump mesh/vtk & co. for ParaView;
# WITH_VTK=0 builds without it (prepare_tree.sh then drops the one unguarded VTK file)
WITH_VTK ?= 1
VTK_DIR := $(if $(filter 1,$(WITH_VTK)),$(lastword $(sort $(wildcard /usr/include/vtk-9*))),)
VTK_VER := $(patsubst /usr/include/vtk-%,%,$(VTK_DIR))
VTK_LIBS := CommonCore IOCore IOXML IOLegacy CommonDataModel IOParallel ParallelCore ParallelMPI \
            IOImage CommonExecutionModel FiltersCore IOParallelXML
VTK_FLAGS := $(if $(VTK_DIR),-DLAMMPS_VTK -I$(VTK_DIR),)
VTK_LDLIBS := $(if $(VTK_DIR),$(foreach l,$(VTK_LIBS),-lvtk$(l)-$(VTK_VER)),)
CXXFLAGS := $(OPT) -g0 -Wno-unused-result -Wno-deprecated-declarations -DLAMMPS_GZIP $(VTK_FLAGS) -MMD -MP
LDLIBS  := $(VTK_LDLIBS) -lstdc++ -lm

SOURCES := $(sort $(wildcard $(SRC)/*.cpp))
OBJECTS := $(patsubst $(SRC)/%.cpp,$(OBJDIR)/%.o,$(SOURCES))

$(EXE): $(OBJECTS)
	@mkdir -p $(dir $@)
	@echo "liggghts.mk: VTK $(if $(VTK_DIR),$(VTK_VER) ($(VTK_DIR)),not used)"
	@# link to a temporary file and rename: a running liggghts keeps its old inode (relinking in place
	@# crashed the runs that were using the binary with SIGILL)
	@mpicxx $(OPT) $(OBJECTS) $(LDLIBS) -o $@.tmp.$$$$ && mv -f $@.tmp.$$$$ $@
	@echo "liggghts.mk: linked $@"

# the compile flags are a prerequisite: switching VTK on/off or OPT recompiles everything
FLAGFILE := $(OBJDIR)/.cxxflags
$(shell mkdir -p $(OBJDIR); echo '$(CXXFLAGS)' | cmp -s - $(FLAGFILE) || echo '$(CXXFLAGS)' > $(FLAGFILE))

$(OBJDIR)/%.o: $(SRC)/%.cpp $(FLAGFILE)
	@mkdir -p $(OBJDIR)
	@$(CXX) $(CXXFLAGS) -I$(SRC) -c $< -o $@ || { echo "liggghts.mk: ERROR: compiling $< failed (see the compiler message above). If it is a src_ext file, fix it there; if pristine, add a patch in src_ext/patches/."; exit 1; }

-include $(OBJECTS:.o=.d)
