// mrvs_prefault.so: an rtld-audit module (rtld-audit(7)) that the launchers name in LD_AUDIT for the
// processes they start (process.h, PrefaultLibrariesInChildren). As the dynamic loader maps each shared
// library, before it relocates it, the library's writable segments are populated in one
// madvise(MADV_POPULATE_WRITE) instead of one page fault per 4 KiB page as the relocations and the static
// constructors write them. On the project's machine a page fault costs about 8.5 us and a populated page
// about 0.7 us; libLLVM, which the camera's libOSMesa needs, has 9.3 MB of writable segments, all of them
// written by its 444 000 relocations (docs/PERFORMANCE.md, "Page faults").
//
// Freestanding: no libc (an audit module lives in a link-map namespace of its own, where a libc of its own
// would be loaded and relocated once more), its two system calls made directly. A kernel before 5.14
// refuses the advice (EINVAL) and the pages fault in as they did.
#include <elf.h>
#include <link.h>

#include <cstdint>

namespace {

#if defined(__x86_64__)
constexpr long kMincore = 27;
constexpr long kMadvise = 28;
long Syscall3(long nr, long a, long b, long c) {
  long ret;
  __asm__ volatile("syscall" : "=a"(ret) : "a"(nr), "D"(a), "S"(b), "d"(c) : "rcx", "r11", "memory");
  return ret;
}
#elif defined(__aarch64__)
constexpr long kMincore = 232;
constexpr long kMadvise = 233;
long Syscall3(long nr, long a, long b, long c) {
  register long x8 __asm__("x8") = nr;
  register long x0 __asm__("x0") = a;
  register long x1 __asm__("x1") = b;
  register long x2 __asm__("x2") = c;
  __asm__ volatile("svc 0" : "+r"(x0) : "r"(x8), "r"(x1), "r"(x2) : "memory");
  return x0;
}
#else
#error "mrvs_prefault: x86-64 and AArch64 only (src/mrvs/common/CMakeLists.txt builds it only there)"
#endif

constexpr long kPopulateWrite = 23;  // MADV_POPULATE_WRITE (Linux 5.14)
constexpr uintptr_t kPage = 4096;    // a larger page refuses the 4 KiB-aligned range: nothing happens

uintptr_t Down(uintptr_t a) { return a & ~(kPage - 1); }
uintptr_t Up(uintptr_t a) { return (a + kPage - 1) & ~(kPage - 1); }

// Whether [addr, addr + len) is mapped (mincore fails with ENOMEM where it is not), so that a library laid
// out without its ELF header at its load address is left alone instead of read where nothing is.
bool Mapped(uintptr_t addr, uintptr_t len) {
  unsigned char vec[16];
  const uintptr_t b = Down(addr);
  const uintptr_t e = Up(addr + len);
  if ((e - b) / kPage > sizeof vec) return false;
  return Syscall3(kMincore, static_cast<long>(b), static_cast<long>(e - b), reinterpret_cast<long>(vec)) == 0;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) unsigned int la_version(unsigned int version) {
  return version < LAV_CURRENT ? version : LAV_CURRENT;
}

// Called once a library is mapped, before its relocation. The program itself (no name) is left alone: it
// is relocated after its libraries and its own writable segments are small.
__attribute__((visibility("default"))) unsigned int la_objopen(struct link_map* map, Lmid_t /*lmid*/,
                                                               uintptr_t* /*cookie*/) {
  if (map->l_name == nullptr || map->l_name[0] == '\0' || map->l_addr == 0) return 0;
  const uintptr_t base = map->l_addr;
  if (!Mapped(base, sizeof(ElfW(Ehdr)))) return 0;
  const auto* eh = reinterpret_cast<const ElfW(Ehdr)*>(base);
  if (eh->e_ident[EI_MAG0] != ELFMAG0 || eh->e_ident[EI_MAG1] != ELFMAG1 || eh->e_ident[EI_MAG2] != ELFMAG2 ||
      eh->e_ident[EI_MAG3] != ELFMAG3 || eh->e_phentsize != sizeof(ElfW(Phdr)))
    return 0;
  const uintptr_t phdrs = base + eh->e_phoff;
  if (!Mapped(phdrs, eh->e_phnum * sizeof(ElfW(Phdr)))) return 0;
  const auto* ph = reinterpret_cast<const ElfW(Phdr)*>(phdrs);
  for (unsigned i = 0; i < eh->e_phnum; ++i) {
    if (ph[i].p_type != PT_LOAD || (ph[i].p_flags & PF_W) == 0) continue;
    const uintptr_t b = Down(base + ph[i].p_vaddr);
    const uintptr_t e = Up(base + ph[i].p_vaddr + ph[i].p_memsz);
    Syscall3(kMadvise, static_cast<long>(b), static_cast<long>(e - b), kPopulateWrite);
  }
  return 0;
}

}  // extern "C"
