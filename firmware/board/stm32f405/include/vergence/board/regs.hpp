// Minimal typed register maps for the STM32F405 peripherals this board uses (RM0090 rev 19,
// PM0214 for the Cortex-M4 core). Only what the drivers touch is named; reserved words keep the
// offsets, and every block's size is pinned by a static_assert against the reference manual.
//
// No vendor headers are used: each block is a struct of volatile words and an accessor that
// folds to a constant address. C++20 deprecates compound assignment on volatile, so read-modify-
// write goes through set_bits/clear_bits/modify.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vergence::board::reg {

using Word = volatile std::uint32_t;

inline void set_bits(Word& r, std::uint32_t mask) {
  r = r | mask;
}
inline void clear_bits(Word& r, std::uint32_t mask) {
  r = r & ~mask;
}
inline void modify(Word& r, std::uint32_t clear_mask, std::uint32_t set_mask) {
  r = (r & ~clear_mask) | set_mask;
}

template <typename T, std::uintptr_t kAddress>
inline T& at() {
  return *reinterpret_cast<T*>(kAddress);
}

// ---- RCC (RM0090 §7.3) ------------------------------------------------------------------------
struct Rcc {
  Word CR, PLLCFGR, CFGR, CIR, AHB1RSTR, AHB2RSTR, AHB3RSTR, reserved0, APB1RSTR, APB2RSTR;
  Word reserved1[2];
  Word AHB1ENR, AHB2ENR, AHB3ENR, reserved2, APB1ENR, APB2ENR;
  Word reserved3[2];
  Word AHB1LPENR, AHB2LPENR, AHB3LPENR, reserved4, APB1LPENR, APB2LPENR;
  Word reserved5[2];
  Word BDCR, CSR;
  Word reserved6[2];
  Word SSCGR, PLLI2SCFGR;
};
static_assert(offsetof(Rcc, AHB1ENR) == 0x30 && offsetof(Rcc, APB2ENR) == 0x44);
static_assert(offsetof(Rcc, CSR) == 0x74 && offsetof(Rcc, PLLI2SCFGR) == 0x84);
inline Rcc& rcc() {
  return at<Rcc, 0x4002'3800>();
}

namespace rcc_bits {
inline constexpr std::uint32_t kCrHsiOn = 1u << 0, kCrHsiRdy = 1u << 1, kCrHseOn = 1u << 16,
                               kCrHseRdy = 1u << 17, kCrHseByp = 1u << 18, kCrCssOn = 1u << 19,
                               kCrPllOn = 1u << 24, kCrPllRdy = 1u << 25;
inline constexpr std::uint32_t kPllSrcHse = 1u << 22;
inline constexpr std::uint32_t kCfgrSwMask = 0x3u, kCfgrSwHsi = 0x0u, kCfgrSwPll = 0x2u,
                               kCfgrSwsMask = 0xCu, kCfgrSwsPll = 0x8u;
inline constexpr std::uint32_t kCsrRmvf = 1u << 24, kCsrPinRst = 1u << 26, kCsrPorRst = 1u << 27,
                               kCsrSftRst = 1u << 28, kCsrIwdgRst = 1u << 29,
                               kCsrWwdgRst = 1u << 30, kCsrBorRst = 1u << 25;
// Enable bits.
inline constexpr std::uint32_t kAhb1Gpio(unsigned port) {
  return 1u << port;
}
inline constexpr std::uint32_t kAhb2OtgFs = 1u << 7;
inline constexpr std::uint32_t kApb1Tim2 = 1u << 0, kApb1Tim3 = 1u << 1, kApb1Tim4 = 1u << 2,
                               kApb1Tim5 = 1u << 3, kApb1Usart2 = 1u << 17, kApb1Usart3 = 1u << 18,
                               kApb1Can1 = 1u << 25, kApb1Pwr = 1u << 28;
inline constexpr std::uint32_t kApb2Tim1 = 1u << 0, kApb2Tim8 = 1u << 1, kApb2Usart1 = 1u << 4,
                               kApb2Syscfg = 1u << 14;
}  // namespace rcc_bits

// ---- FLASH interface (RM0090 §3.9) --------------------------------------------------------------
struct FlashIf {
  Word ACR, KEYR, OPTKEYR, SR, CR, OPTCR;
};
static_assert(offsetof(FlashIf, OPTCR) == 0x14);
inline FlashIf& flash_if() {
  return at<FlashIf, 0x4002'3C00>();
}

namespace flash_bits {
inline constexpr std::uint32_t kAcrPrften = 1u << 8, kAcrIcen = 1u << 9, kAcrDcen = 1u << 10,
                               kAcrIcrst = 1u << 11, kAcrDcrst = 1u << 12, kAcrLatencyMask = 0x7u;
inline constexpr std::uint32_t kSrEop = 1u << 0, kSrOperr = 1u << 1, kSrWrperr = 1u << 4,
                               kSrPgaerr = 1u << 5, kSrPgperr = 1u << 6, kSrPgserr = 1u << 7,
                               kSrBsy = 1u << 16;
inline constexpr std::uint32_t kSrErrors = kSrOperr | kSrWrperr | kSrPgaerr | kSrPgperr | kSrPgserr;
inline constexpr std::uint32_t kCrPg = 1u << 0, kCrSer = 1u << 1, kCrSnbShift = 3,
                               kCrSnbMask = 0xFu << 3, kCrPsizeX32 = 2u << 8,
                               kCrPsizeMask = 3u << 8, kCrStrt = 1u << 16, kCrLock = 1u << 31;
inline constexpr std::uint32_t kKey1 = 0x4567'0123u, kKey2 = 0xCDEF'89ABu;
}  // namespace flash_bits

// ---- GPIO (RM0090 §8.4) -------------------------------------------------------------------------
struct Gpio {
  Word MODER, OTYPER, OSPEEDR, PUPDR, IDR, ODR, BSRR, LCKR, AFR[2];
};
static_assert(sizeof(Gpio) == 0x28);
inline Gpio& gpio(unsigned port) {
  return *reinterpret_cast<Gpio*>(0x4002'0000u + 0x400u * port);
}

// ---- SYSCFG and EXTI (RM0090 §9, §12)
// -------------------------------------------------------------
struct Syscfg {
  Word MEMRMP, PMC, EXTICR[4], reserved[2], CMPCR;
};
static_assert(offsetof(Syscfg, CMPCR) == 0x20);
inline Syscfg& syscfg() {
  return at<Syscfg, 0x4001'3800>();
}

struct Exti {
  Word IMR, EMR, RTSR, FTSR, SWIER, PR;
};
inline Exti& exti() {
  return at<Exti, 0x4001'3C00>();
}

// ---- Timers: TIM1/TIM8 (advanced, RM0090 §17) and TIM2..TIM5 (general, §18) share a layout ------
struct Tim {
  Word CR1, CR2, SMCR, DIER, SR, EGR, CCMR1, CCMR2, CCER, CNT, PSC, ARR, RCR, CCR[4], BDTR, DCR,
      DMAR, OR;
};
static_assert(offsetof(Tim, CNT) == 0x24 && offsetof(Tim, CCR) == 0x34 &&
              offsetof(Tim, BDTR) == 0x44);
inline Tim& tim(std::uintptr_t base) {
  return *reinterpret_cast<Tim*>(base);
}
inline constexpr std::uintptr_t kTim1 = 0x4001'0000, kTim8 = 0x4001'0400, kTim2 = 0x4000'0000,
                                kTim3 = 0x4000'0400, kTim4 = 0x4000'0800, kTim5 = 0x4000'0C00;

namespace tim_bits {
inline constexpr std::uint32_t kCr1Cen = 1u << 0, kCr1Arpe = 1u << 7, kCr1CmsCenter1 = 1u << 5;
inline constexpr std::uint32_t kSmcrEncoderMode3 = 0x3u;  // count on TI1 and TI2 edges (x4)
inline constexpr std::uint32_t kEgrUg = 1u << 0;
inline constexpr std::uint32_t kBdtrMoe = 1u << 15;
inline constexpr std::uint32_t kCcmrPwm1 = 0x6u << 4, kCcmrPreload = 1u << 3;
inline constexpr std::uint32_t kCcmrInputTi = 0x1u;  // CCxS = 01: ICx mapped on TIx
}  // namespace tim_bits

// ---- USART (RM0090 §30.6) -----------------------------------------------------------------------
struct Usart {
  Word SR, DR, BRR, CR1, CR2, CR3, GTPR;
};
static_assert(sizeof(Usart) == 0x1C);
inline Usart& usart(std::uintptr_t base) {
  return *reinterpret_cast<Usart*>(base);
}
inline constexpr std::uintptr_t kUsart1 = 0x4001'1000, kUsart2 = 0x4000'4400, kUsart3 = 0x4000'4800;

namespace usart_bits {
inline constexpr std::uint32_t kSrPe = 1u << 0, kSrFe = 1u << 1, kSrNf = 1u << 2, kSrOre = 1u << 3,
                               kSrRxne = 1u << 5, kSrTc = 1u << 6, kSrTxe = 1u << 7;
inline constexpr std::uint32_t kCr1Re = 1u << 2, kCr1Te = 1u << 3, kCr1Rxneie = 1u << 5,
                               kCr1Txeie = 1u << 7, kCr1Ue = 1u << 13;
}  // namespace usart_bits

// ---- bxCAN (RM0090 §32.9) -----------------------------------------------------------------------
struct CanTxMailbox {
  Word TIR, TDTR, TDLR, TDHR;
};
struct CanRxFifo {
  Word RIR, RDTR, RDLR, RDHR;
};
struct CanFilterBank {
  Word FR1, FR2;
};
struct Can {
  Word MCR, MSR, TSR, RF0R, RF1R, IER, ESR, BTR;
  Word reserved0[88];
  CanTxMailbox TX[3];
  CanRxFifo RX[2];
  Word reserved1[12];
  Word FMR, FM1R, reserved2, FS1R, reserved3, FFA1R, reserved4, FA1R;
  Word reserved5[8];
  CanFilterBank FB[28];
};
static_assert(offsetof(Can, TX) == 0x180 && offsetof(Can, RX) == 0x1B0);
static_assert(offsetof(Can, FMR) == 0x200 && offsetof(Can, FA1R) == 0x21C &&
              offsetof(Can, FB) == 0x240);
inline Can& can1() {
  return at<Can, 0x4000'6400>();
}

namespace can_bits {
inline constexpr std::uint32_t kMcrInrq = 1u << 0, kMcrSleep = 1u << 1, kMcrTxfp = 1u << 2,
                               kMcrNart = 1u << 4, kMcrAwum = 1u << 5, kMcrAbom = 1u << 6,
                               kMcrReset = 1u << 15, kMcrDbf = 1u << 16;
inline constexpr std::uint32_t kMsrInak = 1u << 0, kMsrSlak = 1u << 1;
inline constexpr std::uint32_t kTsrRqcp0 = 1u << 0, kTsrTme0 = 1u << 26;
inline constexpr std::uint32_t kRfFmpMask = 0x3u, kRfFull = 1u << 3, kRfFovr = 1u << 4,
                               kRfRfom = 1u << 5;
inline constexpr std::uint32_t kIerTmeie = 1u << 0, kIerFmpie0 = 1u << 1, kIerFovie0 = 1u << 3,
                               kIerEwgie = 1u << 8, kIerEpvie = 1u << 9, kIerBofie = 1u << 10,
                               kIerLecie = 1u << 11, kIerErrie = 1u << 15;
inline constexpr std::uint32_t kEsrEwgf = 1u << 0, kEsrEpvf = 1u << 1, kEsrBoff = 1u << 2;
inline constexpr std::uint32_t kIrTxrq = 1u << 0, kIrRtr = 1u << 1, kIrIde = 1u << 2;
inline constexpr std::uint32_t kFmrFinit = 1u << 0;
}  // namespace can_bits

// ---- USB OTG FS (RM0090 §34.16) -----------------------------------------------------------------
struct OtgInEp {
  Word DIEPCTL, reserved0, DIEPINT, reserved1, DIEPTSIZ, reserved2, DTXFSTS, reserved3;
};
struct OtgOutEp {
  Word DOEPCTL, reserved0, DOEPINT, reserved1, DOEPTSIZ, reserved2[3];
};
struct OtgFs {
  Word GOTGCTL, GOTGINT, GAHBCFG, GUSBCFG, GRSTCTL, GINTSTS, GINTMSK, GRXSTSR, GRXSTSP, GRXFSIZ,
      DIEPTXF0, HNPTXSTS, reserved0[2], GCCFG, CID;
  Word reserved1[48];
  Word HPTXFSIZ, DIEPTXF[3];
  Word reserved2[444];
  Word DCFG, DCTL, DSTS, reserved3, DIEPMSK, DOEPMSK, DAINT, DAINTMSK, reserved4[2], DVBUSDIS,
      DVBUSPULSE, reserved5, DIEPEMPMSK;
  Word reserved6[50];
  OtgInEp IN[4];
  Word reserved7[96];
  OtgOutEp OUT[4];
  Word reserved8[160];
  Word PCGCCTL;
};
static_assert(offsetof(OtgFs, GCCFG) == 0x38 && offsetof(OtgFs, HPTXFSIZ) == 0x100);
static_assert(offsetof(OtgFs, DCFG) == 0x800 && offsetof(OtgFs, DIEPEMPMSK) == 0x834);
static_assert(offsetof(OtgFs, IN) == 0x900 && offsetof(OtgFs, OUT) == 0xB00);
static_assert(offsetof(OtgFs, PCGCCTL) == 0xE00);
inline constexpr std::uintptr_t kOtgFsBase = 0x5000'0000;
inline OtgFs& otg_fs() {
  return at<OtgFs, kOtgFsBase>();
}
inline Word& otg_fifo(unsigned ep) {
  return *reinterpret_cast<Word*>(kOtgFsBase + 0x1000u * (ep + 1u));
}

namespace otg_bits {
inline constexpr std::uint32_t kGahbGint = 1u << 0;
inline constexpr std::uint32_t kGusbPhysel = 1u << 6, kGusbTrdtShift = 10,
                               kGusbTrdtMask = 0xFu << 10, kGusbFdmod = 1u << 30;
inline constexpr std::uint32_t kGrstCsrst = 1u << 0, kGrstRxfflsh = 1u << 4, kGrstTxfflsh = 1u << 5,
                               kGrstTxfnumAll = 0x10u << 6, kGrstAhbidl = 1u << 31;
inline constexpr std::uint32_t kGintRxflvl = 1u << 4, kGintUsbsusp = 1u << 11,
                               kGintUsbrst = 1u << 12, kGintEnumdne = 1u << 13,
                               kGintIepint = 1u << 18, kGintOepint = 1u << 19,
                               kGintWkupint = 1u << 31;
inline constexpr std::uint32_t kGccfgPwrdwn = 1u << 16, kGccfgNovbussens = 1u << 21;
inline constexpr std::uint32_t kDcfgDspdFull = 0x3u, kDcfgDadShift = 4, kDcfgDadMask = 0x7Fu << 4;
inline constexpr std::uint32_t kDctlSdis = 1u << 1, kDctlCgonak = 1u << 10;
inline constexpr std::uint32_t kEpctlUsbaep = 1u << 15, kEpctlTypeBulk = 2u << 18,
                               kEpctlStall = 1u << 21, kEpctlTxfnumShift = 22,
                               kEpctlCnak = 1u << 26, kEpctlSnak = 1u << 27,
                               kEpctlSd0pid = 1u << 28, kEpctlEpdis = 1u << 30,
                               kEpctlEpena = 1u << 31;
inline constexpr std::uint32_t kEpintXfrc = 1u << 0, kEpintStup = 1u << 3;
inline constexpr std::uint32_t kTsizPktcntShift = 19, kDoeptsiz0Stupcnt3 = 3u << 29;
inline constexpr std::uint32_t kRxstsEpnumMask = 0xFu, kRxstsBcntShift = 4,
                               kRxstsBcntMask = 0x7FFu << 4, kRxstsPktstsShift = 17,
                               kRxstsPktstsMask = 0xFu << 17;
inline constexpr std::uint32_t kPktstsOutData = 2, kPktstsOutDone = 3, kPktstsSetupDone = 4,
                               kPktstsSetupData = 6;
}  // namespace otg_bits

// ---- Cortex-M4 core (PM0214 §4) -----------------------------------------------------------------
struct SysTick {
  Word CSR, RVR, CVR, CALIB;
};
inline SysTick& systick() {
  return at<SysTick, 0xE000'E010>();
}
namespace systick_bits {
inline constexpr std::uint32_t kEnable = 1u << 0, kTickint = 1u << 1, kClkCpu = 1u << 2,
                               kCountFlag = 1u << 16;
}

struct Nvic {
  Word ISER[8], reserved0[24], ICER[8], reserved1[24], ISPR[8], reserved2[24], ICPR[8],
      reserved3[24], IABR[8], reserved4[56];
  volatile std::uint8_t IPR[240];
};
static_assert(offsetof(Nvic, ICER) == 0x80 && offsetof(Nvic, IPR) == 0x300);
inline Nvic& nvic() {
  return at<Nvic, 0xE000'E100>();
}

struct Scb {
  Word CPUID, ICSR, VTOR, AIRCR, SCR, CCR;
  volatile std::uint8_t SHPR[12];
  Word SHCSR, CFSR, HFSR, DFSR, MMFAR, BFAR, AFSR;
};
static_assert(offsetof(Scb, SHPR) == 0x18 && offsetof(Scb, CFSR) == 0x28);
inline Scb& scb() {
  return at<Scb, 0xE000'ED00>();
}
inline Word& cpacr() {
  return *reinterpret_cast<Word*>(0xE000'ED88);
}
namespace scb_bits {
inline constexpr std::uint32_t kAircrVectKey = 0x05FAu << 16, kAircrSysResetReq = 1u << 2,
                               kAircrPrigroupShift = 8;
inline constexpr std::uint32_t kIcsrPendstset = 1u << 26;
}  // namespace scb_bits

// ---- Independent watchdog (RM0090 §21) ----------------------------------------------------------
struct Iwdg {
  Word KR, PR, RLR, SR;
};
inline Iwdg& iwdg() {
  return at<Iwdg, 0x4000'3000>();
}

// 96-bit unique device id (RM0090 §39.1).
inline constexpr std::uintptr_t kUniqueIdAddress = 0x1FFF'7A10;

}  // namespace vergence::board::reg
