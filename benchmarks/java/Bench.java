// Timing server for side-by-side speed measurements against the reference Java microRTS.
//
// Usage: java -cp <classes>:<microRTS jars> Bench
// It reads one command per line on stdin and answers each with one JSON line on stdout, so one warm JVM
// serves a whole benchmark run and its rounds can alternate with the Python side's:
//
//   games MAP AI0 AI1 GAMES MAX_CYCLES UTT CONFLICT
//       GAMES whole games of AI0 (player 0) against AI1 (player 1), with the loop of microRTS's rts.Game (both
//       AIs asked on the same state, player 0's action issued (issueSafe) first, then cycle(), until game over
//       or MAX_CYCLES). Unit IDs restart at 0 each game. AIs are built with their (UnitTypeTable) constructor or
//       with no arguments, fresh for every game.
//       -> {"games":n,"cycles":c,"ns":wall,"cpu_ns":main-thread CPU,"process_cpu_ns":all threads (JIT and GC
//           included),"results":[[winner,cycles],...]}
//   clone MAP CYCLES COPIES
//       plays RandomBiasedAI against itself to cycle CYCLES (or game over), then times COPIES calls of
//       GameState.clone() on that state. -> {"copies":n,"units":u,"ns":wall,"cpu_ns":...}
//   quit
// Errors are answered as {"error":"..."} and the server goes on.
import ai.RandomBiasedAI;
import ai.core.AI;
import java.lang.management.ManagementFactory;
import java.lang.management.ThreadMXBean;
import java.util.Map;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.units.Unit;
import rts.units.UnitTypeTable;

public class Bench {
    static final ThreadMXBean THREADS = ManagementFactory.getThreadMXBean();
    static final com.sun.management.OperatingSystemMXBean OS =
            (com.sun.management.OperatingSystemMXBean) ManagementFactory.getOperatingSystemMXBean();

    static String games(String[] w) throws Exception {
        String map = w[1], ai0 = w[2], ai1 = w[3];
        int games = Integer.parseInt(w[4]), maxCycles = Integer.parseInt(w[5]);
        UnitTypeTable utt = new UnitTypeTable(Integer.parseInt(w[6]), Integer.parseInt(w[7]));
        long ns = 0, cpu = 0, cycles = 0, p0 = OS.getProcessCpuTime();
        StringBuilder results = new StringBuilder();
        for (int g = 0; g < games; g++) {
            Unit.next_ID = 0;
            GameState gs = new GameState(PhysicalGameState.load(map, utt), utt);
            AI a0 = Harness.build(ai0, utt), a1 = Harness.build(ai1, utt);
            a0.reset();
            a1.reset();
            long c0 = THREADS.getCurrentThreadCpuTime(), t0 = System.nanoTime();
            boolean over;
            do {
                PlayerAction pa0 = a0.getAction(0, gs);
                PlayerAction pa1 = a1.getAction(1, gs);
                gs.issueSafe(pa0);
                gs.issueSafe(pa1);
                over = gs.cycle();
            } while (!over && gs.getTime() < maxCycles);
            ns += System.nanoTime() - t0;
            cpu += THREADS.getCurrentThreadCpuTime() - c0;
            cycles += gs.getTime();
            if (g > 0) results.append(',');
            results.append('[').append(gs.winner()).append(',').append(gs.getTime()).append(']');
        }
        long process = OS.getProcessCpuTime() - p0;
        return "{\"games\":" + games + ",\"cycles\":" + cycles + ",\"ns\":" + ns + ",\"cpu_ns\":" + cpu
                + ",\"process_cpu_ns\":" + process + ",\"results\":[" + results + "]}";
    }

    static String clone(String[] w) throws Exception {
        String map = w[1];
        int until = Integer.parseInt(w[2]), copies = Integer.parseInt(w[3]);
        UnitTypeTable utt = new UnitTypeTable(2, 1);
        Unit.next_ID = 0;
        GameState gs = new GameState(PhysicalGameState.load(map, utt), utt);
        AI a0 = new RandomBiasedAI(utt), a1 = new RandomBiasedAI(utt);
        boolean over = false;
        while (!over && gs.getTime() < until) {
            PlayerAction pa0 = a0.getAction(0, gs);
            PlayerAction pa1 = a1.getAction(1, gs);
            gs.issueSafe(pa0);
            gs.issueSafe(pa1);
            over = gs.cycle();
        }
        long sink = 0;
        long c0 = THREADS.getCurrentThreadCpuTime(), t0 = System.nanoTime();
        for (int i = 0; i < copies; i++) sink += gs.clone().getTime();
        long ns = System.nanoTime() - t0, cpu = THREADS.getCurrentThreadCpuTime() - c0;
        return "{\"copies\":" + copies + ",\"units\":" + gs.getUnits().size() + ",\"ns\":" + ns + ",\"cpu_ns\":" + cpu
                + ",\"sink\":" + sink + "}";
    }

    public static void main(String[] args) throws Exception {
        Harness.serve(Map.of("games", Bench::games, "clone", Bench::clone));
    }
}
