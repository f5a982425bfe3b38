"""The CPU description every record and benchmark names, and the bfloat16 check the learner's precision follows."""

from erlap_core.cpu import CpuInfo, cpu_info, native_bfloat16


def test_cpu_info_reads_model_and_flags(tmp_path):
    cpuinfo = tmp_path / 'cpuinfo'
    cpuinfo.write_text('processor\t: 0\nmodel name\t: AMD EPYC 9R14\nflags\t\t: fpu sse2 avx2 fma\n\n'
                       'processor\t: 1\nmodel name\t: AMD EPYC 9R14\nflags\t\t: fpu sse2 avx2 fma\n')
    cpu = cpu_info(cpuinfo)
    assert cpu == CpuInfo('AMD EPYC 9R14', frozenset({'fpu', 'sse2', 'avx2', 'fma'}))
    assert cpu.describe() == 'AMD EPYC 9R14 (avx2 fma)' and not native_bfloat16(cpu)[0]
    assert cpu_info(tmp_path / 'absent').flags == frozenset()
    assert cpu.record() == {'model': 'AMD EPYC 9R14', 'flags': ['avx2', 'fma']}
    assert CpuInfo.from_record(cpu.record()).describe() == cpu.describe()


def test_cpu_info_tells_apart_two_generations_of_one_model_name(tmp_path):
    records = []
    for number in (17, 2):
        cpuinfo = tmp_path / f'cpuinfo{number}'
        cpuinfo.write_text(f'processor\t: 0\ncpu family\t: 25\nmodel\t\t: {number}\nmodel name\t: AMD EPYC\n'
                           'flags\t\t: avx2 fma avx512f avx512_bf16\n')
        records.append(cpu_info(cpuinfo).record())
    assert records[0]['generation'] == 'family 25 model 17' and records[1]['generation'] == 'family 25 model 2'
    assert records[0] != records[1] and records[0]['flags'] == records[1]['flags']
    assert cpu_info(tmp_path / 'cpuinfo2').describe() == 'AMD EPYC, family 25 model 2 (avx2 fma avx512f avx512_bf16)'
    assert CpuInfo.from_record(records[1]) == CpuInfo('AMD EPYC', frozenset({'avx2', 'fma', 'avx512f', 'avx512_bf16'}),
                                                  'family 25 model 2')


def test_bfloat16_is_native_with_either_flag_unless_onednn_is_capped_below_it():
    amx = CpuInfo('x', frozenset({'avx2', 'amx_bf16', 'amx_tile'}))
    assert native_bfloat16(amx, {}) == (True, 'amx_bf16')
    assert native_bfloat16(CpuInfo('x', frozenset({'avx512_bf16'})), {'ONEDNN_MAX_CPU_ISA': 'ALL'})[0]
    capped, why = native_bfloat16(amx, {'ONEDNN_MAX_CPU_ISA': 'avx512_core'})
    assert not capped and 'ONEDNN_MAX_CPU_ISA=AVX512_CORE' in why
    assert native_bfloat16(CpuInfo('x', frozenset({'avx2', 'avx512f'})), {}) == (False, 'no AMX-BF16 or AVX512-BF16')
