/* TCG plugin for the PIL test: counts the guest instructions executed between two marker
 * addresses, once per pass, and writes one count per line to a file.
 *
 *   -plugin libvergence_insn_counter.so,begin=0xADDR,end=0xADDR,out=/path/counts.txt
 *
 * Every instruction adds one to a counter (inline, exact); the first instruction of the
 * `begin` marker snapshots it, the first of the `end` marker writes the difference. The head
 * controller's PIL image calls pil_tick_begin() and pil_tick_end() around the core's servo
 * tick, so each line is the cost of one tick (plus the two calls). Single vCPU.
 *
 * With profile=FILE it also counts how often each guest PC in flash executes (inline, so
 * the run keeps its pace) and writes "0xPC count" lines to FILE at exit; addr2line -f -e ELF
 * maps them to functions and source lines. The counts cover the whole run, not only the
 * ticks: read those of the functions only the tick runs (Controller::tick and its callees).
 *
 * With worst=FILE (and worst_after=N, worst_before=M) it records the PCs of every pass, in the
 * order they ran, and writes those of the costliest pass after the N-th and before the M-th
 * to FILE at exit, one "0xPC" a line after a "# pass P: C instructions" header: the trace of
 * the worst tick, for addr2line. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_v1.h"

VERGENCE_QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;

static uint64_t executed;
static uint64_t begin_addr, end_addr;
static uint64_t at_begin;
static int inside;
static uint64_t passes;
static FILE* out;

/* Per-PC counts (profile=): one counter per halfword of flash (Thumb instructions are
 * halfword-aligned), 1 MiB at 0x08000000. */
#define PROFILE_BASE 0x08000000u
#define PROFILE_SLOTS (0x100000u / 2u)
static uint64_t* profile;
static const char* profile_path;

/* The worst pass's trace (worst=): the current pass's PCs and the costliest one's. */
#define TRACE_MAX 16384u
static const char* worst_path;
static uint64_t worst_after, worst_before = UINT64_MAX;
static uint64_t trace[TRACE_MAX], worst_trace[TRACE_MAX];
static uint64_t trace_n, worst_n, worst_pass, worst_count;

static void on_trace(unsigned int vcpu, void* udata) {
  (void)vcpu;
  if (inside && trace_n < TRACE_MAX) trace[trace_n++] = (uint64_t)(uintptr_t)udata;
}

static void on_begin(unsigned int vcpu, void* udata) {
  (void)vcpu;
  (void)udata;
  at_begin = executed;
  inside = 1;
  trace_n = 0;
}

static void on_end(unsigned int vcpu, void* udata) {
  (void)vcpu;
  (void)udata;
  if (!inside) return;
  inside = 0;
  ++passes;
  const uint64_t count = executed - at_begin;
  fprintf(out, "%" PRIu64 "\n", count);
  if (worst_path && passes > worst_after && passes < worst_before && count > worst_count) {
    worst_count = count;
    worst_pass = passes;
    worst_n = trace_n;
    memcpy(worst_trace, trace, trace_n * sizeof trace[0]);
  }
  if (passes % 1024 == 0) fflush(out);
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t pc = qemu_plugin_insn_vaddr(insn);
    if (pc == begin_addr) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    if (pc == end_addr) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1);
    if (profile && pc >= PROFILE_BASE && (pc - PROFILE_BASE) / 2u < PROFILE_SLOTS) {
      qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64,
                                                 &profile[(pc - PROFILE_BASE) / 2u], 1);
    }
    if (worst_path) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_trace, QEMU_PLUGIN_CB_NO_REGS,
                                             (void*)(uintptr_t)pc);
    }
  }
}

static void on_exit_cb(qemu_plugin_id_t id, void* udata) {
  (void)id;
  (void)udata;
  char line[128];
  snprintf(line, sizeof line, "insn_counter: %" PRIu64 " passes, %" PRIu64 " instructions\n",
           passes, executed);
  qemu_plugin_outs(line);
  if (out) fclose(out);
  out = NULL;
  if (profile) {
    FILE* f = fopen(profile_path, "w");
    if (f) {
      for (uint32_t i = 0; i < PROFILE_SLOTS; ++i) {
        if (profile[i] != 0) fprintf(f, "0x%08x %" PRIu64 "\n", PROFILE_BASE + 2u * i, profile[i]);
      }
      fclose(f);
    }
    free(profile);
    profile = NULL;
  }
  if (worst_path) {
    FILE* f = fopen(worst_path, "w");
    if (f) {
      fprintf(f, "# pass %" PRIu64 ": %" PRIu64 " instructions\n", worst_pass, worst_count);
      for (uint64_t i = 0; i < worst_n; ++i)
        fprintf(f, "0x%08" PRIx64 "\n", worst_trace[i]);
      fclose(f);
    }
  }
}

VERGENCE_QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info,
                                                    int argc, char** argv) {
  (void)info;
  const char* path = NULL;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "begin=", 6) == 0) {
      begin_addr = strtoull(argv[i] + 6, NULL, 0);
    } else if (strncmp(argv[i], "end=", 4) == 0) {
      end_addr = strtoull(argv[i] + 4, NULL, 0);
    } else if (strncmp(argv[i], "out=", 4) == 0) {
      path = argv[i] + 4;
    } else if (strncmp(argv[i], "profile=", 8) == 0) {
      profile_path = argv[i] + 8;
    } else if (strncmp(argv[i], "worst=", 6) == 0) {
      worst_path = argv[i] + 6;
    } else if (strncmp(argv[i], "worst_after=", 12) == 0) {
      worst_after = strtoull(argv[i] + 12, NULL, 0);
    } else if (strncmp(argv[i], "worst_before=", 13) == 0) {
      worst_before = strtoull(argv[i] + 13, NULL, 0);
    } else {
      fprintf(stderr,
              "insn_counter: unknown argument '%s' (expected begin=, end=, out=, profile=,"
              " worst=, worst_after=, worst_before=)\n",
              argv[i]);
      return -1;
    }
  }
  if (begin_addr == 0 || end_addr == 0 || path == NULL) {
    fprintf(stderr, "insn_counter: needs begin=ADDR,end=ADDR,out=FILE\n");
    return -1;
  }
  out = fopen(path, "w");
  if (!out) {
    fprintf(stderr, "insn_counter: cannot open %s\n", path);
    return -1;
  }
  if (profile_path) {
    profile = calloc(PROFILE_SLOTS, sizeof *profile);
    if (!profile) {
      fprintf(stderr, "insn_counter: no memory for the profile\n");
      return -1;
    }
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit_cb, NULL);
  return 0;
}
