// Games of the reference CoacAI (or any AI) on Java microRTS, with a digest of every state, for agreement checks.
//
// Usage: java -cp <classes>:<microRTS jars> CoacGames
// It reads one command per line on stdin and answers each with one JSON line on stdout (one warm JVM per run):
//
//   games MAP AI0 AI1 GAMES MAX_CYCLES
//       GAMES whole games of AI0 (player 0) against AI1 (player 1) with the loop of microRTS's rts.Game, unit-type
//       table 2, cancel-both; unit IDs restart at 0 each game; fresh AIs (UnitTypeTable constructor) each game.
//       -> {"results":[[winner,cycles,crc,max0_ns,sum0_ns,max1_ns,sum1_ns,cmax0_ns,csum0_ns,cmax1_ns,csum1_ns],...]}
//          crc: CRC-32 chained over every state after every cycle, each written as
//          "T;R0,R1;" followed by "ID,Type,player,x,y,hitpoints,resources;" for every unit in unit-list order
//          (the same text BeClone's benchmark digests); maxP_ns/sumP_ns: the longest and the total getAction time
//          of player P in the game (wall clock, nanoseconds); cmaxP_ns/csumP_ns: the same in CPU time of the thread.
//   quit
// Errors are answered as {"error":"..."} and the server goes on.
import ai.core.AI;
import java.lang.management.ManagementFactory;
import java.lang.management.ThreadMXBean;
import java.nio.charset.StandardCharsets;
import java.util.Map;
import java.util.zip.CRC32;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.units.Unit;
import rts.units.UnitTypeTable;

public class CoacGames {
    static final ThreadMXBean THREADS = ManagementFactory.getThreadMXBean();

    static String stateText(GameState gs) {
        StringBuilder b = new StringBuilder();
        b.append(gs.getTime()).append(';').append(gs.getPlayer(0).getResources()).append(',')
                .append(gs.getPlayer(1).getResources()).append(';');
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            b.append(u.getID()).append(',').append(u.getType().name).append(',').append(u.getPlayer()).append(',')
                    .append(u.getX()).append(',').append(u.getY()).append(',').append(u.getHitPoints()).append(',')
                    .append(u.getResources()).append(';');
        }
        return b.toString();
    }

    static String games(String[] w) throws Exception {
        String map = w[1], ai0 = w[2], ai1 = w[3];
        int games = Integer.parseInt(w[4]), maxCycles = Integer.parseInt(w[5]);
        UnitTypeTable utt = new UnitTypeTable(2, 1);
        StringBuilder results = new StringBuilder();
        for (int g = 0; g < games; g++) {
            Unit.next_ID = 0;
            GameState gs = new GameState(PhysicalGameState.load(map, utt), utt);
            AI a0 = Harness.build(ai0, utt), a1 = Harness.build(ai1, utt);
            a0.reset();
            a1.reset();
            CRC32 crc = new CRC32();
            long max0 = 0, sum0 = 0, max1 = 0, sum1 = 0, cmax0 = 0, csum0 = 0, cmax1 = 0, csum1 = 0;
            boolean over;
            do {
                long c0 = THREADS.getCurrentThreadCpuTime(), t0 = System.nanoTime();
                PlayerAction pa0 = a0.getAction(0, gs);
                long c1 = THREADS.getCurrentThreadCpuTime(), t1 = System.nanoTime();
                PlayerAction pa1 = a1.getAction(1, gs);
                long c2 = THREADS.getCurrentThreadCpuTime(), t2 = System.nanoTime();
                max0 = Math.max(max0, t1 - t0);
                sum0 += t1 - t0;
                max1 = Math.max(max1, t2 - t1);
                sum1 += t2 - t1;
                cmax0 = Math.max(cmax0, c1 - c0);
                csum0 += c1 - c0;
                cmax1 = Math.max(cmax1, c2 - c1);
                csum1 += c2 - c1;
                gs.issueSafe(pa0);
                gs.issueSafe(pa1);
                over = gs.cycle();
                crc.update(stateText(gs).getBytes(StandardCharsets.UTF_8));
            } while (!over && gs.getTime() < maxCycles);
            if (g > 0) results.append(',');
            results.append('[').append(gs.winner()).append(',').append(gs.getTime()).append(',').append(crc.getValue())
                    .append(',').append(max0).append(',').append(sum0).append(',').append(max1).append(',')
                    .append(sum1).append(',').append(cmax0).append(',').append(csum0).append(',').append(cmax1)
                    .append(',').append(csum1).append(']');
        }
        return "{\"results\":[" + results + "]}";
    }

    public static void main(String[] args) throws Exception {
        Harness.serve(Map.of("games", CoacGames::games));
    }
}
