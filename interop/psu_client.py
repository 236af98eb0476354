"""Real third-party clients vs. `smartjoint emulate psu` on a pty: pyvisa over
pyvisa-py (LF framing, as QCoDeS and plain pyvisa users send) and PyMeasure's
Aim-TTi PL class with a two-channel CPX subclass (CR LF framing, `V<n>V`).

    python psu_client.py /dev/pts/N LOAD_OHM
"""
import sys

import pyvisa
from pymeasure.instruments import Instrument
from pymeasure.instruments.aimtti.aimttiPL import PLBase, PLChannel


class CPX200DP(PLBase):
    """The CPX200DP speaks the PL-P command set with 60 V / 10 A outputs."""

    ch_1 = Instrument.ChannelCreator(PLChannel, "1", voltage_range=[0, 60], current_range=[0, 10])
    ch_2 = Instrument.ChannelCreator(PLChannel, "2", voltage_range=[0, 60], current_range=[0, 10])

    def __init__(self, adapter, name="Aim-TTi CPX200DP", **kwargs):
        super().__init__(adapter, name, **kwargs)


def check(label, got, expected):
    print(f"{label}: {got!r}")
    assert got == expected, f"{label}: expected {expected!r}"


def main():
    port, load = sys.argv[1], float(sys.argv[2])
    rm = pyvisa.ResourceManager("@py")
    inst = rm.open_resource(f"ASRL{port}::INSTR", read_termination="\r\n", write_termination="\n", timeout=2000)
    idn = inst.query("*IDN?")
    print(f"pyvisa *IDN?: {idn!r}")
    assert "CPX200DP" in idn
    inst.write("V1 12.5")
    inst.write("I1 0.5")
    inst.write("OP1 1")
    check("pyvisa V1?", inst.query("V1?"), "V1 12.50")
    check("pyvisa I1?", inst.query("I1?"), "I1 0.500")
    # Constant current into the load: 0.5 A, 0.5·R volts.
    check("pyvisa I1O?", inst.query("I1O?"), "0.500A")
    check("pyvisa V1O?", inst.query("V1O?"), f"{0.5 * load:.2f}V")
    inst.write("V2 3;I2 1;OP2 1")
    check("pyvisa compound then I2O?", inst.query("I2O?"), "1.000A" if 3 / load > 1 else f"{3 / load:.3f}A")
    inst.write("OPALL 0")
    check("pyvisa OP1?", inst.query("OP1?"), "0")
    # A malformed command gets no reply: the query that waits for one times out.
    inst.timeout = 300
    try:
        inst.query("BOGUS")
        raise AssertionError("BOGUS got a reply")
    except pyvisa.errors.VisaIOError:
        print("pyvisa BOGUS: no reply (timeout), as on a real unit")
    inst.close()

    psu = CPX200DP(f"ASRL{port}::INSTR", timeout=2000)
    print(f"pymeasure id: {psu.id!r}")
    psu.ch_1.current_limit = 0.4
    psu.ch_1.voltage_setpoint = 12  # sent as V1V 12 (the verify form)
    psu.ch_1.output_enabled = True
    check("pymeasure voltage_setpoint", psu.ch_1.voltage_setpoint, 12.0)
    check("pymeasure current_limit", psu.ch_1.current_limit, 0.4)
    check("pymeasure current", psu.ch_1.current, 0.4)
    check("pymeasure voltage", round(psu.ch_1.voltage, 2), round(0.4 * load, 2))
    check("pymeasure output_enabled", psu.ch_1.output_enabled, True)
    psu.all_outputs_enabled = False
    check("pymeasure output after OPALL 0", psu.ch_1.output_enabled, False)
    psu.adapter.close()
    print("ok")


if __name__ == "__main__":
    main()
