// Games on the reference Java microRTS with a digest of every game and one seat's decision times.
//
// Usage: java -cp <classes>:<microRTS jars> DigestGames
// One command per line on stdin, one JSON line per answer on stdout (one warm JVM serves a whole run):
//
//   games MAP AI0 AI1 GAMES MAX_CYCLES SEAT
//       GAMES whole games with microRTS's loop (unit-type table 2, cancel-both; both AIs asked on the same
//       state, player 0's action issued first, then cycle(), until game over or MAX_CYCLES), fresh AIs and
//       unit IDs from 0 each game. For each game: the winner, the cycles, a CRC-32 of every state after every
//       cycle written without unit IDs as "t;[r0, r1];Type,player,x,y,hp,carried;..." (units in list order;
//       IDs left out because bots that simulate on copies advance Java's one ID counter), and the wall-clock
//       time and the main thread's CPU time of SEAT's getAction calls (count, sums and maxima, in ns).
//       -> {"games":[{"winner":w,"cycles":c,"crc":x,"dec_n":n,"dec_ns":s,"dec_max_ns":m,"dec_cpu_ns":s,
//           "dec_cpu_max_ns":m},...]}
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

public class DigestGames {
    static final ThreadMXBean THREADS = ManagementFactory.getThreadMXBean();

    static String line(GameState gs) {
        StringBuilder b = new StringBuilder();
        b.append(gs.getTime()).append(";[").append(gs.getPlayer(0).getResources()).append(", ")
         .append(gs.getPlayer(1).getResources()).append("];");
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            b.append(u.getType().name).append(',').append(u.getPlayer()).append(',').append(u.getX()).append(',')
             .append(u.getY()).append(',').append(u.getHitPoints()).append(',').append(u.getResources()).append(';');
        }
        return b.toString();
    }

    static String games(String[] w) throws Exception {
        String map = w[1], ai0 = w[2], ai1 = w[3];
        int games = Integer.parseInt(w[4]), maxCycles = Integer.parseInt(w[5]), seat = Integer.parseInt(w[6]);
        UnitTypeTable utt = new UnitTypeTable(2, 1);
        StringBuilder out = new StringBuilder("{\"games\":[");
        for (int g = 0; g < games; g++) {
            Unit.next_ID = 0;
            GameState gs = new GameState(PhysicalGameState.load(map, utt), utt);
            AI a0 = Harness.build(ai0, utt), a1 = Harness.build(ai1, utt);
            a0.reset();
            a1.reset();
            CRC32 crc = new CRC32();
            long decN = 0, decNs = 0, decMax = 0, decCpu = 0, decCpuMax = 0;
            boolean over;
            do {
                long c0 = THREADS.getCurrentThreadCpuTime(), t0 = System.nanoTime();
                PlayerAction pa0 = a0.getAction(0, gs);
                long c1 = THREADS.getCurrentThreadCpuTime(), t1 = System.nanoTime();
                PlayerAction pa1 = a1.getAction(1, gs);
                long c2 = THREADS.getCurrentThreadCpuTime(), t2 = System.nanoTime();
                long dt = seat == 0 ? t1 - t0 : t2 - t1, dc = seat == 0 ? c1 - c0 : c2 - c1;
                decN++;
                decNs += dt;
                decMax = Math.max(decMax, dt);
                decCpu += dc;
                decCpuMax = Math.max(decCpuMax, dc);
                gs.issueSafe(pa0);
                gs.issueSafe(pa1);
                over = gs.cycle();
                crc.update(line(gs).getBytes(StandardCharsets.UTF_8));
            } while (!over && gs.getTime() < maxCycles);
            if (g > 0) out.append(',');
            out.append("{\"winner\":").append(gs.winner()).append(",\"cycles\":").append(gs.getTime())
               .append(",\"crc\":").append(crc.getValue()).append(",\"dec_n\":").append(decN)
               .append(",\"dec_ns\":").append(decNs).append(",\"dec_max_ns\":").append(decMax)
               .append(",\"dec_cpu_ns\":").append(decCpu).append(",\"dec_cpu_max_ns\":").append(decCpuMax).append('}');
        }
        return out.append("]}").toString();
    }

    public static void main(String[] args) throws Exception {
        Harness.serve(Map.of("games", DigestGames::games));
    }
}
