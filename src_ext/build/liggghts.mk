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
CXXFLAGS := $(OPT) -g0 -Wno-unused-result -Wno-deprecated-declarations -DLAMMPS_GZIP -MMD -MP
LDLIBS  := -lstdc++ -lm

SOURCES := $(sort $(wildcard $(SRC)/*.cpp))
OBJECTS := $(patsubst $(SRC)/%.cpp,$(OBJDIR)/%.o,$(SOURCES))

$(EXE): $(OBJECTS)
	@mkdir -p $(dir $@)
	@mpicxx $(OPT) $(OBJECTS) $(LDLIBS) -o $@
	@echo "liggghts.mk: linked $@"

$(OBJDIR)/%.o: $(SRC)/%.cpp
	@mkdir -p $(OBJDIR)
	@$(CXX) $(CXXFLAGS) -I$(SRC) -c $< -o $@ || { echo "liggghts.mk: ERROR: compiling $< failed (see the compiler message above). If it is a src_ext file, fix it there; if pristine, add a patch in src_ext/patches/."; exit 1; }

-include $(OBJECTS:.o=.d)
