"""The CPU this process runs on: its model, the instruction sets that matter to the learner, and whether it
computes bfloat16 matrix products natively.

Read from /proc/cpuinfo, so nodes that never load torch (and the scripts that write run records) name the
machine the same way the learner does. The machines a project like this runs on change from day to day:
an Intel CPU with AMX runs a bfloat16 product ~4x faster than float32, an AVX2-only CPU ~60x slower.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

# flags that decide the learner's speed, in the order a reader compares machines by
VECTOR_FLAGS = ('avx2', 'fma', 'avx512f', 'avx512_vnni', 'avx512_bf16', 'amx_tile', 'amx_bf16')
# either one runs bfloat16 dot products in hardware (oneDNN's bf16 kernels need one of them)
BF16_FLAGS = ('amx_bf16', 'avx512_bf16')
# environment variables that cap the instruction sets torch's libraries use: set together to AVX2 on an
# AMX machine, they make it stand in for an AVX2-only CPU (BENCHMARKS.md, "Machines")
ISA_CAPS = ('ONEDNN_MAX_CPU_ISA', 'ATEN_CPU_CAPABILITY', 'MKL_ENABLE_INSTRUCTIONS')
# values of oneDNN's ONEDNN_MAX_CPU_ISA that still allow its bf16 kernels; any other cap rules them out
BF16_ISA_CAPS = frozenset({
    'ALL', 'DEFAULT', 'AVX512_CORE_BF16', 'AVX512_CORE_FP16', 'AVX512_CORE_AMX', 'AVX512_CORE_AMX_FP16',
    'AVX10_1_512', 'AVX10_1_512_AMX', 'AVX10_1_512_AMX_FP16', 'AVX10_2_512', 'AVX10_2_512_AMX_2'})


@dataclass(frozen=True)
class CpuInfo:
    model: str
    flags: frozenset[str]
    # 'family 26 model 2': a VM's model name can be just 'AMD EPYC', the same for CPUs whose learner
    # updates differ 2x at the same flags; '' where /proc/cpuinfo does not say
    generation: str = ''

    def vector_flags(self) -> list[str]:
        return [f for f in VECTOR_FLAGS if f in self.flags]

    def name(self) -> str:
        return f'{self.model}, {self.generation}' if self.generation else self.model

    def describe(self) -> str:
        """'<model>, <generation> (<the flags of VECTOR_FLAGS it has>)': what every benchmark and record
        names."""
        return f'{self.name()} ({" ".join(self.vector_flags()) or "no AVX2"})'

    def record(self) -> dict:
        fields = {'model': self.model, 'flags': self.vector_flags()}
        return {**fields, 'generation': self.generation} if self.generation else fields

    @classmethod
    def from_record(cls, record: dict) -> CpuInfo:
        """The CPU a run record names (record()'s inverse, its flags those of VECTOR_FLAGS it had)."""
        return cls(record['model'], frozenset(record.get('flags', ())), record.get('generation', ''))


def machine_line(environ=os.environ) -> str:
    """The line every benchmark prints first: the CPU, and any instruction-set cap in force."""
    caps = [f'{name}={environ[name]}' for name in ISA_CAPS if environ.get(name)]
    return f'CPU: {cpu_info().describe()}' + (f'; capped by {" ".join(caps)}' if caps else '')


def cpu_info(path: str | os.PathLike = '/proc/cpuinfo') -> CpuInfo:
    """The first processor's model name, flags and generation (x86's cpu family and model numbers); an
    unknown model and no flags where the file is absent (not Linux)."""
    try:
        text = Path(path).read_text(errors='replace')
    except OSError:
        return CpuInfo('unknown CPU', frozenset())
    first: dict[str, str] = {}
    for line in text.splitlines():
        key, _, value = line.partition(':')
        first.setdefault(key.strip(), value.strip())
    family, number = first.get('cpu family'), first.get('model')
    return CpuInfo(first.get('model name', 'unknown CPU'), frozenset(first.get('flags', '').split()),
                   f'family {family} model {number}' if family and number else '')


def native_bfloat16(cpu: CpuInfo, environ=os.environ) -> tuple[bool, str]:
    """Whether bfloat16 products run natively here, and a short reason a log line can carry."""
    have = [f for f in BF16_FLAGS if f in cpu.flags]
    if not have:
        return False, 'no AMX-BF16 or AVX512-BF16'
    cap = environ.get('ONEDNN_MAX_CPU_ISA', '').strip().upper()
    if cap and cap not in BF16_ISA_CAPS:
        return False, f'{" and ".join(have)} present, but ONEDNN_MAX_CPU_ISA={cap} rules out its bf16 kernels'
    return True, ' and '.join(have)
