// microRTS's reference servers of the socket protocol, on a port of our choosing.
//
// Usage: java -cp <classes>:<microRTS jars> SocketServer --port N [--language json|xml] [--ai CLASS]
//
// Runs ai.socket.JSONSocketWrapperAI.runServer (or XMLSocketWrapperAI.runServer) with the AI
// (default ai.abstraction.WorkerRush), built with a UnitTypeTable of version 2 as GameRunner builds
// AIs; the client's utt message replaces that table. This is what `java ai.socket.JSONSocketWrapperAI`
// does, except for the port (microRTS's main always uses 9898) and the table it starts with.
import ai.core.AIWithComputationBudget;
import ai.socket.JSONSocketWrapperAI;
import ai.socket.XMLSocketWrapperAI;
import rts.units.UnitTypeTable;

public class SocketServer {
    public static void main(String[] args) throws Exception {
        int port = 9898;
        String language = "json", ai = "ai.abstraction.WorkerRush";
        for (int i = 0; i < args.length; i += 2) {
            String k = args[i], v = args[i + 1];
            switch (k) {
                case "--port": port = Integer.parseInt(v); break;
                case "--language": language = v; break;
                case "--ai": ai = v; break;
                default: throw new IllegalArgumentException("unknown option " + k);
            }
        }
        AIWithComputationBudget bot = (AIWithComputationBudget) GameRunner.build(ai, new UnitTypeTable(2));
        System.out.println("serving " + ai + " in " + language + " on port " + port);
        System.out.flush();
        if (language.equals("xml")) XMLSocketWrapperAI.runServer(bot, port);
        else JSONSocketWrapperAI.runServer(bot, port);
    }
}
